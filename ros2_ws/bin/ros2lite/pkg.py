"""ros2 pkg prefix: where a package is installed, as ros2pkg finds it."""

from ros2lite.run import package_prefix


def add_parser(command):
    p = command('pkg', 'Various package related sub-commands')
    sub = p.add_subparsers(dest='pkg_verb', metavar='verb', required=True)
    prefix = sub.add_parser('prefix', help='Output the prefix path of a package')
    prefix.add_argument('package_name', help='The package name')
    prefix.add_argument('--share', action='store_true',
                        help='Show share directory for the package')
    prefix.set_defaults(main=prefix_main)


def prefix_main(args):
    found = package_prefix(args.package_name)
    if found is None:
        raise ValueError('Package not found')
    print(found / 'share' / args.package_name if args.share else found)
