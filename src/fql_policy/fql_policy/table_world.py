"""The learner's side of a table's recipe: the world it learns or runs in (the sim's
parameters, asked once, or the robot's), and one warning when a table meets a world or
an input unlike its recipe's."""

from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient

from fql_policy.recipe import COMPARED, WORLD_KEYS, box_recipe, describe, mismatches
from fql_sim.config import ROBOT_WORLD


class TableWorld:
    def __init__(self, node, settings, recipe):
        self.node, self.settings, self.recipe = node, settings, recipe
        self.world = {} if settings.reset_service else dict(ROBOT_WORLD)
        self.sim = settings.reset_service.rpartition('/')[0]
        self.client = None  # made when asked: six clients fewer in every wait until then
        if not settings.reset_service:
            self.compare()

    def ask(self):
        """Ask the sim for its world, once (call when its reset service is up)."""
        if self.client is not None or not self.sim:
            return
        self.client = AsyncParameterClient(self.node, self.sim)
        self.client.get_parameters(list(WORLD_KEYS)).add_done_callback(self.on_world)

    def on_world(self, future):
        if future.exception() is not None:
            self.node.get_logger().warning(f'could not read the sim\'s world: '
                                           f'{future.exception()}; the table records none')
            return
        values = [parameter_value_to_python(v) for v in future.result().values]
        self.world = {k: v for k, v in zip(WORLD_KEYS, values, strict=True) if v is not None}
        try:  # read once, here: a table saved later must not fail on a file since moved
            self.world.update(box_recipe(self.world) if self.world.get('world') == 'shapes'
                              else {})
        except ValueError as err:
            self.node.get_logger().warning(f"the sim's sonar box: {err}; the table records "
                                           'none')
        self.compare()

    def compare(self):
        if not self.recipe:
            return
        own = {k: getattr(self.settings, k) for k in COMPARED if hasattr(self.settings, k)}
        wrong = mismatches(self.recipe, {**self.world, **own})
        if wrong:
            self.node.get_logger().warning(
                f'this table was trained unlike where it runs: {describe(wrong)}. It may '
                'walk into walls it would have avoided in its own world (docs/results.md, '
                '"Robustness")')
