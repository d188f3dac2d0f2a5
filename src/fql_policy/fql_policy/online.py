"""Online learning from a stream of sonar scans, as the learner node runs it (ROS-free).

Each scan closes the previous step (reward, eq. 4 update) and opens the next
(an action). A collision is a reading below `collision_distance`; it ends the
episode as terminal. With a reset service (the sim) an ended episode waits for
the reset; without one (the robot) the learner turns away until clear and does
not learn from the recovery.
"""

import math
from collections import deque
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from fql_policy.agent import Agent, AgentConfig
from fql_policy.fuzzify import phi_of
from fql_policy.policies import CommitTurns
from fql_policy.roam import LookConfig, Roam, RoamConfig
from fql_sim.config import WorldConfig
from fql_sonar import Action
from fql_sonar.fuzzy_kernels import fuzzy_memberships
from fql_sonar.reward import NewGround, RewardConfig, reward_of, step_reward

STATS_WINDOW = 20  # episodes behind the logged means


@dataclass(frozen=True)
class OnlineConfig:
    agent: AgentConfig = field(default_factory=AgentConfig)
    learning: bool = True
    reward: RewardConfig = field(default_factory=RewardConfig)
    collision_distance: float = 0.02  # m: a reading below this is contact
    clear_distance: float = 0.15  # m: recovery ends when every reading is above this
    steps_per_episode: int = WorldConfig.steps_per_episode
    commit_turns: bool = False  # running a table: policies.CommitTurns (learning: ignored)
    roam: RoamConfig | None = None  # running a table: fql_policy.roam (learning: ignored)
    look: LookConfig | None = None  # the same

    def __post_init__(self):
        if self.collision_distance >= self.clear_distance:
            raise ValueError('collision_distance must be below clear_distance')
        if self.steps_per_episode < 1:
            raise ValueError('steps_per_episode must be >= 1')


class Event(StrEnum):
    """What a scan was to the learner."""

    STEP = 'step'
    INVALID = 'invalid'  # NaN reading: dropped
    COLLISION = 'collision'
    TRUNCATED = 'truncated'  # the episode's last step
    RECOVERING = 'recovering'  # backing away from a collision with no reset service


class Decision(NamedTuple):
    action: Action | None  # None: stop
    event: Event


@dataclass
class Episode:
    reward: float = 0.0
    steps: int = 0
    collision: bool = False


class OnlineLearner:
    def __init__(self, config=None, q=None, seed=None):
        self.config = config or OnlineConfig()
        self.agent = Agent(self.config.agent, seed=seed, q=q)
        self.episode = Episode()
        self.episodes = 0  # ended episodes
        self.finished = deque(maxlen=STATS_WINDOW)  # the latest ended episodes
        self.previous = None  # (phi, choice) awaiting its reward
        self.recovering = False
        self.steps = 0  # closed steps, learning or not
        self.contacts = 0  # collisions seen in the readings, recoveries not counted again
        self.ground = NewGround(1)
        self.cell = None  # where the last scan was taken (`NewGround` cells), if known
        running = not self.config.learning
        self.commit = CommitTurns() if self.config.commit_turns and running else None
        turns = self.config.roam or self.config.look
        self.roam = Roam(self.config.roam, 1, seed, self.config.look) if turns and running \
            else None

    def interrupt(self):
        """Stale or invalid input: the next scan does not close a step."""
        self.previous = None
        self._forget_turns()

    def _forget_turns(self):
        if self.commit:
            self.commit.reset()
        if self.roam:
            self.roam.reset()

    def on_scan(self, ranges_m, min_range_m, max_range_m, can_reset, live_m=None, cell=None):
        """ranges_m: (left, front, right) in metres, REP 117, what the state is made of;
        live_m: the readings of this scan, if the state is made of more (the sonar
        memory). A contact is what the sonars read now: a remembered echo is a belief,
        and odometry drift brings one nearer than the body. cell: where the robot is
        (`fql_sonar.reward.cell_of` its odometry), for the new-cell reward. Returns a
        Decision."""
        self.cell = cell
        ranges = [float(r) for r in ranges_m]
        live = ranges if live_m is None else [float(r) for r in live_m]
        if any(math.isnan(r) for r in ranges + live):
            self.interrupt()
            return Decision(None, Event.INVALID)
        cfg = self.config
        mu, _ = fuzzy_memberships(ranges, min_range_m, max_range_m)  # for phi and the reward
        phi = phi_of(mu, cfg.agent.active_threshold)[0]
        nearest = min(max(r, 0.0) for r in live)  # -inf: too close, so 0
        # At Range's float32: 2 cm, a sonar's least reading, arrives as 0.0199999995 m.
        nearest = np.float32(nearest)
        collided = nearest < np.float32(cfg.collision_distance)
        if self.recovering:
            if nearest <= np.float32(cfg.clear_distance):
                return Decision(_away(ranges), Event.RECOVERING)
            self.recovering = False
        if self.previous is not None:
            reward = self._reward(mu, collided)
            if cfg.learning:
                self.agent.update(*self.previous, reward, phi, collided)
            self.episode.reward += reward
            self.episode.steps += 1
            self.steps += 1
            self.previous = None
        if collided:
            self.contacts += 1
            if self.episode.steps:
                self._end(collision=True)
            if can_reset:
                return Decision(None, Event.COLLISION)
            self.recovering = True
            return Decision(_away(ranges), Event.COLLISION)
        truncated = self.episode.steps >= cfg.steps_per_episode
        if truncated:
            self._end(collision=False)
            if can_reset:
                return Decision(None, Event.TRUNCATED)
        if not self.episode.steps:  # the ground an episode starts on is not new to it
            self.ground.reset([0], [cell])
        choice = self.agent.act(phi, explore=cfg.learning)
        self.previous = (phi, choice)
        action = int(self.commit([choice.action])[0]) if self.commit else choice.action
        if self.roam:
            action = int(self.roam([action], [ranges])[0])
        return Decision(Action(action), Event.TRUNCATED if truncated else Event.STEP)

    def _reward(self, mu, collided):
        cfg = self.config
        sonar = reward_of(mu)[0]
        turned = self.previous[1].action != Action.FORWARD
        reward = float(step_reward(sonar, collided, turned, cfg.reward))
        stride = not (turned or collided)
        return reward + cfg.reward.new_cell_reward * self.ground.entered([self.cell], [stride])[0]

    def _end(self, collision):
        self.episode.collision = collision
        self.finished.append(self.episode)
        self.episodes += 1
        self.episode = Episode()
        self.agent.begin_episode()
        self.previous = None
        self._forget_turns()

    def stats(self):
        """(episodes, mean reward, collision rate, mean steps) over the last STATS_WINDOW."""
        recent = self.finished
        if not recent:
            return self.episodes, math.nan, math.nan, math.nan
        return (self.episodes, float(np.mean([e.reward for e in recent])),
                float(np.mean([e.collision for e in recent])),
                float(np.mean([e.steps for e in recent])))


def _away(ranges):
    """Turn toward the more open side."""
    return Action.TURN_LEFT if ranges[0] >= ranges[2] else Action.TURN_RIGHT
