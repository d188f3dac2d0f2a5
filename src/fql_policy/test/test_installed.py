from pathlib import Path

import pytest

from fql_policy.installed import params_file


def test_an_uninstalled_package_is_named_with_what_to_source(monkeypatch, tmp_path):
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    with pytest.raises(ValueError, match="fql_policy is not in the ament index .* q_table.yaml"):
        params_file('q_table.yaml')


def test_the_installed_table_is_the_shipped_one():
    # The workspace's install links or copies the repository's params/.
    shipped = Path(__file__).resolve().parents[3] / 'params' / 'q_table.yaml'
    assert params_file('q_table.yaml').read_text() == shipped.read_text()
