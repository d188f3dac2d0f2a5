"""The ros2 command line: verbs, their options, and the help that says what this is."""

import argparse
import os
import signal
import sys

from ros2lite import bag, param, pkg, run, topic

WHY = """This is a subset of ros2cli for the pip-wheel install of this workspace:
ros2cli is on no package registry it can reach. It has `ros2 run`, `ros2 topic
list|echo|hz|pub`, `ros2 param dump`, `ros2 bag record|play|info` and `ros2 pkg prefix`,
with the same arguments and output as ros2cli for what it covers. A real ros2 on PATH always takes
precedence (env.sh adds this one only when there is none)."""


def build_parser():
    parser = argparse.ArgumentParser(prog='ros2', description=WHY,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    verbs = parser.add_subparsers(dest='verb', metavar='verb', required=True)

    def command(name, summary):
        return verbs.add_parser(name, help=summary, description=f'{summary}\n\n{WHY}',
                                formatter_class=argparse.RawDescriptionHelpFormatter)

    for module in (run, topic, param, bag, pkg):
        module.add_parser(command)
    return parser


def main(argv=None):
    # SIGTERM as Ctrl-C: the scripts stop their children with it (a child started with &
    # ignores SIGINT), and `bag record` must close its bag either way.
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.main(args)
    except KeyboardInterrupt:
        return 0
    except BrokenPipeError:  # `ros2 topic echo ... | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (RuntimeError, ValueError) as err:
        return str(err)  # printed to stderr with status 1, as ros2cli does
