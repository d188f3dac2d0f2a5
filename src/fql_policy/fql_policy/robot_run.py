"""A table and the hand-written controller as the robot runs them, for the shape world's
benches and figures."""

from dataclasses import fields

from fql_policy.policies import Greedy, committed, fuzzy_baseline
from fql_policy.qtable import load_q_table
from fql_policy.roam import LookConfig
from fql_sonar.sonar_filter import FilterConfig
from fql_sonar.sonar_memory import MEMORY_SETTINGS, MemoryConfig


def as_the_robot_runs(table, look=None, look_start=LookConfig.start):
    """({name: a maker of the policy}, the filter, the memory, the LookConfig or None) of
    the table and the hand-written controller as the robot runs them: the recipe's filter
    and memory settings, committed turns, and looks as the table's run map says (or as
    `look` does, if not None), with look_start looks before the first stride."""
    q, meta = load_q_table(table)
    looking = (meta.get('run') or {}).get('look', False) if look is None else look
    recipe = meta.get('recipe') or {}
    filt = FilterConfig(**{f.name: recipe[f'sonar_{f.name}'] for f in fields(FilterConfig)
                           if f'sonar_{f.name}' in recipe})
    memory = MemoryConfig(**{f: recipe[f'memory_{f}'] for f, *_ in MEMORY_SETTINGS
                             if f'memory_{f}' in recipe})
    policies = {'table': lambda: committed(Greedy(q, meta['fusion'])),
                'hand-written': lambda: committed(fuzzy_baseline)}
    return policies, filt, memory, LookConfig(start=look_start) if looking else None
