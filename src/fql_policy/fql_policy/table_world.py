"""The learner's side of a table's recipe: the world it learns or runs in (the sim's
parameters, asked once, or the robot's), and one warning when a table meets a world or
an input unlike its recipe's."""

from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient

from fql_policy.recipe import ROBOT_WORLD, WORLD_KEYS, describe, mismatches


class TableWorld:
    def __init__(self, node, settings, recipe):
        self.node, self.settings, self.recipe = node, settings, recipe
        self.world = {} if settings.reset_service else dict(ROBOT_WORLD)
        self.asked = False
        sim = settings.reset_service.rpartition('/')[0]
        self.client = AsyncParameterClient(node, sim) if sim else None
        if not settings.reset_service:
            self.compare()

    def ask(self):
        """Ask the sim for its world, once (call when its reset service is up)."""
        if self.asked or self.client is None:
            return
        self.asked = True
        self.client.get_parameters(list(WORLD_KEYS)).add_done_callback(self.on_world)

    def on_world(self, future):
        if future.exception() is not None:
            self.node.get_logger().warning(f'could not read the sim\'s world: '
                                           f'{future.exception()}; the table records none')
            return
        values = [parameter_value_to_python(v) for v in future.result().values]
        self.world = {k: v for k, v in zip(WORLD_KEYS, values, strict=True) if v is not None}
        self.compare()

    def compare(self):
        if not self.recipe:
            return
        here = {**self.world, **{k: getattr(self.settings, k) for k in
                                 ('sonar_hold_scans', 'sonar_hold_below_m')}}
        wrong = mismatches(self.recipe, here)
        if wrong:
            self.node.get_logger().warning(
                f'this table was trained unlike where it runs: {describe(wrong)}. It may '
                'walk into walls it would have avoided in its own world (docs/results.md, '
                '"Robustness")')
