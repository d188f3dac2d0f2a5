"""Q-tables as ROS 2 parameter files that `--ros-args --params-file` loads as they are.

The file carries what is needed to refuse a table that does not fit: its
shape, the action names and the membership model. Since table_format 2 it also carries
its recipe (the world and the input it was trained with, a nested `recipe:` map, which
rcl reads as `recipe.NAME` parameters) and, last, a digest of everything before it: a
file cut short anywhere, or edited, is refused. Files without table_format still load.
"""

import errno
import fcntl
import glob
import hashlib
import json
import math
import os
import re
import shutil
import stat
import tempfile
from pathlib import Path

import numpy as np
import yaml

from fql_policy.agent import N_ACTIONS
from fql_policy.recipe import check_recipe, check_run
from fql_sonar.actions import ACTION_NAMES
from fql_sonar.fuzzy import CENTRES_CM, N_STATES, SPREAD

NODE = 'learner'
MODEL = {
    'q_table_shape': [N_STATES, N_ACTIONS],
    'actions': list(ACTION_NAMES),
    'membership_centres_cm': [float(c) for c in CENTRES_CM],
    'membership_spread': float(SPREAD),
}


TABLE_FORMAT = 2
CHECKED = ('table_format', 'digest')  # what the file says of itself, not of the table


def digest(params):
    """sha256 of the parameters but the digest, as YAML gives them back."""
    body = {k: v for k, v in params.items() if k != 'digest'}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def check_digest(params, where=''):
    """Refuse a table_format 2 file whose digest is missing or wrong."""
    if 'table_format' not in params:
        return
    if params['table_format'] != TABLE_FORMAT:
        raise QTableError(f'{where}table_format is {params["table_format"]!r}; this version '
                          f'reads {TABLE_FORMAT} and files without one')
    if params.get('digest') != digest(params):
        raise QTableError(f'{where}the digest does not match its content: the file was cut '
                          'short or edited (remove table_format and digest to load it '
                          'unchecked)')


def check_table(params, where=''):
    """check_digest, then the recipe against the declarations, and the run map."""
    check_digest(params, where)
    try:
        if 'recipe' in params:
            check_recipe(params['recipe'])
        if 'run' in params:
            check_run(params['run'])
    except ValueError as err:
        raise QTableError(f'{where}{err}') from None


# A complete table also says how much training is behind it: a file cut short after
# q_table would otherwise restart the counts at 0.
COUNTS = ('episodes', 'steps')


class QTableError(ValueError):
    """A Q-table file that is unreadable or does not fit this model."""


def save_q_table(path, q, node=NODE, recipe=None, run=None, **meta):
    """Write q (27, 3), meta, the recipe (a flat dict of settings) and the run map (how
    the table is run: fql_policy.recipe.RUN_KEYS) atomically: a crash leaves the previous
    file."""
    q = np.asarray(q, dtype=float)
    if q.shape != (N_STATES, N_ACTIONS):
        raise QTableError(f'q_table must be {N_STATES}x{N_ACTIONS}, got {q.shape}')
    if not np.isfinite(q).all():
        raise QTableError('q_table holds NaN or inf')
    params = {'table_format': TABLE_FORMAT, 'q_table': [float(v) for v in q.ravel()], **MODEL}
    for key, value in meta.items():
        if key in params or key in ('recipe', 'run', *CHECKED):
            raise QTableError(f'{key} is written by save_q_table itself')
        params[key] = _param_value(key, value)
    if recipe:
        params['recipe'] = {key: _param_value(key, value) for key, value in recipe.items()
                            if value is not None}  # ROS parameters have no null
    if run:
        check_run(run)
        params['run'] = dict(run)
    params['digest'] = digest(params)
    text = yaml.safe_dump({node: {'ros__parameters': params}}, default_flow_style=None,
                          sort_keys=False, width=100)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_temps(path)
    _write_atomically(path, text.encode())


def _write_atomically(path, content):
    """A temp file in path's folder (mkstemp: O_EXCL, so never a link's target), fsync,
    rename over path: a crash leaves the old file, and a link at path is replaced."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.{os.getpid()}.',
                               suffix='.tmp')
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp's 0600 would hide the table from others
        with os.fdopen(fd, 'wb') as f:
            f.write(content)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def _remove_stale_temps(path):
    """Temp files of saves that were killed between mkstemp and rename. Each names its
    writer's PID: another live writer's is its save under way, and stays."""
    for stale in path.parent.glob(f'.{glob.escape(path.name)}.*.tmp'):
        pid = stale.name[len(path.name) + 2:].split('.')[0]
        if pid.isdigit() and int(pid) != os.getpid() and _alive(int(pid)):
            continue
        stale.unlink(missing_ok=True)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


MIN_FREE_BYTES = 1 << 16  # a table file is 3 kB; a save writes a second copy first


def hold_save_path(path):
    """Make path this process's to save to while the returned file stays open; a second
    process is refused, with the first one's PID. The lock goes with its process, so a
    killed learner leaves nothing to clean up.

    Neither save_path nor its lock file may be a link: whoever could plant one in the
    save folder would have the learner (root, on a robot) write wherever it points."""
    path = Path(path)
    if path.is_dir():
        raise QTableError(f'save_path {path} is a folder: name a file in it, for example '
                          f'{path / "q_table.yaml"}')
    if path.is_symlink():
        raise QTableError(f'save_path {path} is a symbolic link (to {os.readlink(path)}): '
                          'name the file itself')
    lock_path = path.with_name(f'.{path.name}.lock')
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        lock = _open_lock(lock_path)
        free = shutil.disk_usage(path.parent).free
    except OSError as err:  # checked now: learning for an hour to lose it all at exit
        raise QTableError(f'save_path {path} cannot be written: {err}') from None
    if free < MIN_FREE_BYTES:
        lock.close()
        raise QTableError(f'save_path {path}: its disk has {free} bytes free, too few to '
                          'save a table')
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.seek(0)
        owner = lock.read().strip() or 'another process'
        lock.close()
        raise QTableError(f'{path} is the save_path of process {owner}, which is running: '
                          'give each learner its own save_path') from None
    lock.seek(0)
    lock.truncate()
    lock.write(str(os.getpid()))
    lock.flush()
    return lock


def _open_lock(lock_path):
    """The lock file, opened without following a link or blocking on a FIFO; anything
    but a plain file of one name is refused."""
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
    try:
        fd = os.open(lock_path, flags, 0o644)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise OSError(f'its lock file {lock_path} is a symbolic link: remove it') from None
        raise
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
        os.close(fd)
        raise OSError(f'its lock file {lock_path} is not a plain file of its own: remove it')
    os.set_blocking(fd, True)
    return os.fdopen(fd, 'r+')


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def keep_backup(path):
    """Copy path to path.bak (when it exists) before a table not loaded from it
    replaces it; returns the backup's path or None. A link at either name is not
    followed: path must be a plain file, and path.bak is replaced, never written
    through."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        return None
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise QTableError(f'{path} is a symbolic link: no backup is read through it') \
                from None
        raise
    with os.fdopen(fd, 'rb') as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            raise QTableError(f'{path} is not a plain file: no backup is made of it')
        content = f.read()
    backup = path.with_name(path.name + '.bak')
    _write_atomically(backup, content)
    return backup


def _param_value(key, value):
    """ROS parameters are scalars or lists of one type."""
    if isinstance(value, list | tuple):
        items = [_param_value(key, v) for v in value]
        if len({type(v) for v in items}) > 1:
            raise QTableError(f'{key} mixes types: {value!r}')
        return items
    if isinstance(value, np.generic):
        value = value.item()
    for kind in (bool, int, str):
        if isinstance(value, kind):
            return kind(value)  # an enum member (Fusion.FQL) is written as its plain value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise QTableError(f'{key} is not finite: {value}')
        return value
    raise QTableError(f'{key} must be a bool, int, float or str, got {type(value).__name__}')


def load_q_table(path):
    """(q (27, 3), meta dict) from a file written by save_q_table.

    Raises QTableError naming the field that is missing, corrupt or mismatched.
    """
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise QTableError(f'cannot read Q-table {path}: {err}') from err
    if not isinstance(doc, dict) or len(doc) != 1:
        raise QTableError(f'{path}: expected one node name at the top, like "{NODE}:"')
    (node, body), = doc.items()
    params = body.get('ros__parameters') if isinstance(body, dict) else None
    if not isinstance(params, dict):
        raise QTableError(f'{path}: {node} has no ros__parameters mapping')
    q = q_from_params(params, f'{path}: ')
    check_table(params, f'{path}: ')
    meta = {k: v for k, v in params.items()
            if k != 'q_table' and k not in MODEL and k not in CHECKED}
    return q, meta


def q_from_params(params, where=''):
    """The Q-table in a parameter dict (as a file or a node holds them).

    Raises QTableError naming the field that is missing, corrupt or mismatched.
    """
    for key, expected in MODEL.items():
        if params.get(key) is None:
            raise QTableError(f'{where}missing {key}: not a complete Q-table file')
        value = params[key]
        if (list(value) if isinstance(value, list | tuple) else value) != expected:
            raise QTableError(f'{where}{key} is {value!r}, this model needs {expected!r}')
    values = params.get('q_table')
    if not isinstance(values, list | tuple) or not all(isinstance(v, float) for v in values):
        raise QTableError(f'{where}q_table must be a list of floats')
    if len(values) != N_STATES * N_ACTIONS:
        raise QTableError(
            f'{where}q_table has {len(values)} values, q_table_shape needs {N_STATES * N_ACTIONS}'
        )
    q = np.array(values, dtype=float).reshape(N_STATES, N_ACTIONS)
    if not np.isfinite(q).all():
        raise QTableError(f'{where}q_table holds NaN or inf')
    return q


def node_matches(key, fqn):
    """Whether a params-file key (`learner`, `/ns/learner`, `/**`, `/*/learner`) applies
    to the node with fully qualified name fqn, as rcl matches them."""
    parts = [p for p in str(key).split('/') if p]
    pattern = ''.join('(/[^/]+)*' if p == '**' else '/[^/]+' if p == '*' else '/' + re.escape(p)
                      for p in parts)
    return re.fullmatch(pattern or '/', fqn) is not None


def _sections(files):
    """(file, key, params) of every table in the files; unreadable files are rcl's to
    report."""
    for path in files:
        try:
            doc = yaml.safe_load(Path(path).read_text())
        except (OSError, UnicodeDecodeError, yaml.YAMLError):
            continue
        for key, body in (doc.items() if isinstance(doc, dict) else ()):
            params = body.get('ros__parameters') if isinstance(body, dict) else None
            if isinstance(params, dict) and 'q_table' in params:
                yield Path(path), key, params


def table_sources(files, fqn):
    """(the file the node's q_table comes from or None, [(file, key)] of tables in
    those files that are for other nodes, the params of the node's table or {})."""
    source, others, section = None, [], {}
    for path, key, params in _sections(files):
        if node_matches(key, fqn):
            source, section = path, params
        else:
            others.append((path, key))
    return source, others, section
