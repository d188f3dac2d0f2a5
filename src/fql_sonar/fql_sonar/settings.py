"""Settings declared once (ROS-free). A table of (field, type, lowest, highest, help)
rows, as fql_sim.sonar.SONAR_EFFECTS, gives a config its checks, `train` and `evaluate`
their options (fql_policy.cli) and the learner its parameters (prefix + field)."""

UNITS = ('_m', '_deg')


def check(config, table):
    """ValueError naming the config and the first field outside [lowest, highest]."""
    for field, _, low, high, _ in table:
        value = getattr(config, field)
        if not low <= value <= high:
            raise ValueError(f'{type(config).__name__}: {field} must be in [{low}, {high}], '
                             f'got {value!r}')


def option(field, prefix=''):
    """The command line's name of a field: --<prefix><field> less its unit, in dashes."""
    for unit in UNITS:
        field = field.removesuffix(unit)
    return '--' + (prefix + field).replace('_', '-')
