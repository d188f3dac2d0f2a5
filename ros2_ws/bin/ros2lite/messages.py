"""Messages as ros2cli shows and reads them: YAML and CSV out, YAML values in."""

import array

import yaml


def to_plain(value, truncate=128):
    """A message as nested dicts and lists, in field order (as rosidl_runtime_py)."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {name: to_plain(getattr(value, name), truncate)
                for name in value.get_fields_and_field_types()}
    if isinstance(value, list | tuple | array.array) or type(value).__name__ == 'ndarray':
        items = [to_plain(v, truncate) for v in list(value)]
        if truncate and len(items) > truncate:
            items = [*items[:truncate], '...']
        return items
    if isinstance(value, bytes):
        return list(value)
    if isinstance(value, str) and truncate and len(value) > truncate:
        return value[:truncate] + '...'
    if hasattr(value, 'item'):  # numpy scalars
        return value.item()
    return value


def to_yaml(msg, truncate=128):
    return yaml.dump(to_plain(msg, truncate), allow_unicode=True, width=4096,
                     default_flow_style=False, sort_keys=False)


def to_csv(msg, truncate=128):
    def flat(v):
        if isinstance(v, dict):
            for x in v.values():
                yield from flat(x)
        elif isinstance(v, list):
            for x in v:
                yield from flat(x)
        else:
            yield str(v)

    return ','.join(flat(to_plain(msg, truncate)))


def fill(msg, values, where=''):
    """Set fields from a dict, as `ros2 topic pub` does; names the bad field."""
    if not isinstance(values, dict):
        raise ValueError(f'{where or "message"}: expected a mapping of fields, got {values!r}')
    fields = msg.get_fields_and_field_types()
    for name, value in values.items():
        if name not in fields:
            raise ValueError(f"{msg.__class__.__name__} has no field '{where}{name}'; "
                             f'it has {", ".join(fields)}')
        current = getattr(msg, name)
        if hasattr(current, 'get_fields_and_field_types'):
            fill(current, value, f'{where}{name}.')
            continue
        if isinstance(current, float) and isinstance(value, int | float):
            value = float(value)
        try:
            setattr(msg, name, value)
        except (AssertionError, TypeError, ValueError) as err:
            raise ValueError(f'field {where}{name}: cannot take {value!r} ({err})') from err
    return msg


def parse_values(text):
    values = yaml.safe_load(text) if text else {}
    return {} if values is None else values
