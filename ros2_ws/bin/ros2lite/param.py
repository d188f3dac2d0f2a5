"""ros2 param dump: a running node's parameters as a parameter file."""


import yaml
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import GetParameters, ListParameters

from ros2lite.graph import command_node, spin

VALUE_FIELDS = {
    ParameterType.PARAMETER_BOOL: 'bool_value',
    ParameterType.PARAMETER_INTEGER: 'integer_value',
    ParameterType.PARAMETER_DOUBLE: 'double_value',
    ParameterType.PARAMETER_STRING: 'string_value',
    ParameterType.PARAMETER_BYTE_ARRAY: 'byte_array_value',
    ParameterType.PARAMETER_BOOL_ARRAY: 'bool_array_value',
    ParameterType.PARAMETER_INTEGER_ARRAY: 'integer_array_value',
    ParameterType.PARAMETER_DOUBLE_ARRAY: 'double_array_value',
    ParameterType.PARAMETER_STRING_ARRAY: 'string_array_value',
}


def add_parser(command):
    p = command('param', 'Various param related sub-commands')
    sub = p.add_subparsers(dest='param_verb', metavar='verb', required=True)
    dump = sub.add_parser('dump', help='Show all of the parameters of a node in a YAML file '
                          'format')
    dump.add_argument('node_name', help='Name of the ROS node')
    dump.add_argument('--timeout', type=float, default=5.0,
                      help='seconds to wait for the node (default: 5)')
    dump.set_defaults(main=dump_main)


def call(node, srv_type, name, request, timeout):
    client = node.create_client(srv_type, name)
    if not client.wait_for_service(timeout_sec=timeout):
        raise RuntimeError(f'Node not found: {name.rsplit("/", 1)[0]}')
    future = client.call_async(request)
    spin(node, until=future.done)
    return future.result()


def dump_main(args):
    name = args.node_name if args.node_name.startswith('/') else '/' + args.node_name
    with command_node('_ros2cli_param_dump') as node:
        names = call(node, ListParameters, f'{name}/list_parameters',
                     ListParameters.Request(), args.timeout).result.names
        values = call(node, GetParameters, f'{name}/get_parameters',
                      GetParameters.Request(names=names), args.timeout).values
    params = {}
    for key, value in sorted(zip(names, values, strict=True)):
        field = VALUE_FIELDS.get(value.type)
        if field:  # unset parameters are left out, as ros2cli does
            v = getattr(value, field)
            params[key] = list(v) if not isinstance(v, bool | int | float | str) else v
    print(yaml.dump({name: {'ros__parameters': params}}, default_flow_style=False,
                    sort_keys=False, width=100), end='')
    return 0
