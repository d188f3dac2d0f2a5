"""Declare a node's parameters from one table, with descriptions and ranges."""

import dataclasses
from dataclasses import dataclass

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.parameter import Parameter


@dataclass(frozen=True)
class Param:
    name: str
    default: object
    description: str
    low: float | None = None
    high: float | None = None
    # Declared with the default's type and no value: None unless a file or -p gives one,
    # so the node can tell a value given from its default.
    optional: bool = False


def _descriptor(p):
    d = ParameterDescriptor(description=p.description)
    if p.low is not None:
        if isinstance(p.default, bool) or not isinstance(p.default, int | float):
            raise TypeError(f'{p.name}: a range needs a number')
        if isinstance(p.default, int):
            d.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high), step=0)]
        else:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(p.low), to_value=float(p.high), step=0.0)]
    return d


def declare(node, params):
    """Declare every Param; returns {name: value}.

    Raises ValueError naming the parameter when an override has the wrong type
    or is out of range, so main() can say so and exit.
    """
    values = {}
    for p in params:
        try:
            default = Parameter.Type.from_parameter_value(p.default) if p.optional else \
                p.default
            values[p.name] = node.declare_parameter(p.name, default, _descriptor(p)).value
        except (InvalidParameterTypeException, InvalidParameterValueException) as err:
            raise ValueError(f'parameter {p.name}: {err}') from err
    return values


def settle(node, values):
    """Set optional parameters ({name: value}) to the values the node runs with. rclpy's
    get_parameters answers nothing at all when one asked for is unset, so `ros2 param
    dump` of the node would fail. Call before refuse_changes."""
    node.set_parameters([Parameter(name, value=value) for name, value in values.items()])


def settings_type(name, params):
    """A frozen dataclass with a field per Param, typed by its default: the node reads
    `settings.name`, and a misspelt name fails at once."""
    return dataclasses.make_dataclass(
        name, [(p.name, type(p.default) | None if p.optional else type(p.default))
               for p in params], frozen=True)


def refuse_changes(node, live=(), check=None, own=lambda: False):
    """Refuse a run-time change (`ros2 param set`) of every parameter but those in live,
    with the reason: the node read them once, at start, and a change that answers yes
    and does nothing misleads. check(name, value) may refuse a live change with a reason
    (a str); None takes it. While own() is true the node is setting its own parameters,
    and everything passes. Call after every declaration: declaring runs this too."""

    def on_set(params):
        if own():
            return SetParametersResult(successful=True)
        for p in params:
            if p.name not in live:
                return SetParametersResult(successful=False, reason=(
                    f'{p.name} takes effect at start: restart the node with '
                    f'-p {p.name}:=...'))
            reason = check(p.name, p.value) if check else None
            if reason:
                return SetParametersResult(successful=False, reason=f'{p.name}: {reason}')
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
