"""Parameter files installed with fql_policy (share/fql_policy/params): the shipped
tables and the learner's settings, found from any folder."""

from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory


def params_file(name):
    """share/fql_policy/params/<name>; ValueError if fql_policy is not installed."""
    try:
        share = get_package_share_directory('fql_policy')
    except PackageNotFoundError as err:
        raise ValueError(f'fql_policy is not in the ament index (source the workspace\'s '
                         f'install/setup.bash), so it has no installed {name}') from err
    return Path(share) / 'params' / name
