"""Each setting is declared once, in a table of (field, type, lowest, highest, help):
the configs' checks, `train`'s and `evaluate`'s options and the nodes' parameters are
made from the tables. This walks every row of every table."""

import pytest

from fql_policy import evaluate, learner_node, train
from fql_policy.agent import AGENT_SETTINGS, AgentConfig
from fql_sim import sim_node
from fql_sim.config import WorldConfig
from fql_sim.motion import MOTION_SIZES
from fql_sim.sonar import SONAR_EFFECTS
from fql_sonar.reward import REWARD_SETTINGS, RewardConfig
from fql_sonar.ros.params import Param
from fql_sonar.settings import option
from fql_sonar.sonar_filter import FILTER_SETTINGS, FilterConfig
from fql_sonar.sonar_memory import MEMORY_SETTINGS, MemoryConfig

# (config, its table, the learner's parameter prefix, the tool that has its options)
LEARNER_TABLES = [
    (FilterConfig, FILTER_SETTINGS, 'sonar_', evaluate.parse_args, ''),
    (MemoryConfig, MEMORY_SETTINGS, 'memory_', evaluate.parse_args, 'memory_'),
    (RewardConfig, REWARD_SETTINGS, '', train.parse_args, ''),
    (AgentConfig, AGENT_SETTINGS, '', train.parse_args, ''),
]
ROWS = [(config, row, prefix, parse, flag)
        for config, table, prefix, parse, flag in LEARNER_TABLES for row in table]
NEEDED = {evaluate.parse_args: ['--baseline', 'fuzzy'], train.parse_args: []}


def ids(case):
    return case[1][0]


@pytest.mark.parametrize('case', ROWS, ids=ids)
def test_the_learner_declares_each_setting_as_its_table_says(case):
    config, (field, kind, low, high, text), prefix, _, _ = case
    declared = {p.name: p for p in learner_node.PARAMS}[prefix + field]
    # The memory's settings and the filter's hold, unless given, are a table's recipe's
    # when it is run.
    running = prefix == 'memory_' or prefix == 'sonar_' and field in ('hold_scans',
                                                                      'hold_below_m')
    assert declared.description.startswith(text)
    assert declared == Param(prefix + field, getattr(config(), field), declared.description,
                             low, high, optional=running)
    assert type(getattr(config(), field)) is kind


@pytest.mark.parametrize('case', ROWS, ids=ids)
def test_each_setting_is_an_option_that_defaults_to_its_configs_value(case):
    config, (field, kind, low, high, _), _, parse, prefix = case
    flag = option(field, prefix)
    assert getattr(parse(NEEDED[parse]), field) == getattr(config(), field)
    value = kind(high)
    assert getattr(parse([*NEEDED[parse], flag, str(value)]), field) == value


@pytest.mark.parametrize('case', ROWS, ids=ids)
def test_each_config_refuses_a_value_past_its_bounds_by_name(case):
    config, (field, kind, low, high, _), _, _, _ = case
    for bad in (low - 1, high + 1):
        with pytest.raises(ValueError, match=rf'{config.__name__}: {field} must be in'):
            config(**{field: kind(bad)})


@pytest.mark.parametrize('row', SONAR_EFFECTS + MOTION_SIZES, ids=lambda r: r[0])
def test_the_sim_declares_each_effect_and_size_as_its_table_says(row):
    field, kind, low, high, text = row
    (param,) = sim_node.preset_params({}, [row])
    assert (param.name, param.description, param.low, param.high) == (field, text, low, high)
    assert type(param.default) is kind and param.default == getattr(WorldConfig(), field)

