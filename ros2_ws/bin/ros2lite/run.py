"""ros2 run: an executable from the ament index, as ros2run finds it."""

import argparse
import ctypes
import functools
import os
import shlex
import signal
import subprocess
from pathlib import Path

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def add_parser(command):
    p = command('run', 'Run a package specific executable')
    p.add_argument('--prefix', help='Prefix command, which should go before the executable. '
                   "Command must be wrapped in quotes if it contains spaces "
                   "(e.g. --prefix 'gdb -ex run --args').")
    p.add_argument('package_name', help='Name of the ROS package')
    p.add_argument('executable_name', help='Name of the executable')
    p.add_argument('argv', nargs=argparse.REMAINDER,
                   help='Pass arbitrary arguments to the executable')
    p.set_defaults(main=main)


def package_prefix(name):
    """The prefix holding the package in the ament index, or None."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        marker = Path(prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages' / name
        if prefix and marker.is_file():
            return Path(prefix)
    return None


def executables(prefix, package):
    lib = prefix / 'lib' / package
    if not lib.is_dir():
        return []
    return sorted(p.name for p in lib.iterdir() if p.is_file() and os.access(p, os.X_OK))


def main(args):
    prefix = package_prefix(args.package_name)
    if prefix is None:
        raise RuntimeError(f"Package '{args.package_name}' not found")
    found = executables(prefix, args.package_name)
    if args.executable_name not in found:
        choices = ''.join(f'\n- {name}' for name in found) or '\n(none)'
        return f'No executable found\nExecutables of {args.package_name}:{choices}'
    path = prefix / 'lib' / args.package_name / args.executable_name
    cmd = [*shlex.split(args.prefix or ''), str(path), *args.argv]
    # Its own session: a terminal's Ctrl-C reaches only us, and we pass it on once,
    # so a node that saves on SIGINT is not interrupted a second time while saving.
    # A closed terminal (SIGHUP) is passed on as SIGTERM, which nodes save on, and
    # if we are killed outright the kernel sends the node SIGTERM (PR_SET_PDEATHSIG).
    proc = subprocess.Popen(cmd, start_new_session=True,
                            preexec_fn=functools.partial(_die_with_parent, os.getpid()))
    forward = {signal.SIGINT: signal.SIGINT, signal.SIGTERM: signal.SIGTERM,
               signal.SIGHUP: signal.SIGTERM}
    for sig, to in forward.items():
        signal.signal(sig, lambda _s, _frame, to=to: proc.send_signal(to))
    return proc.wait()


def _die_with_parent(parent):
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM) != 0:
        raise OSError(ctypes.get_errno(), 'prctl(PR_SET_PDEATHSIG) failed')
    if os.getppid() != parent:  # the wrapper died before prctl took effect
        os.kill(os.getpid(), signal.SIGTERM)
