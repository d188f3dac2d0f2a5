from pathlib import Path

import pytest

from fql_policy.params_files import FILES, entry, text

PARAMS_DIR = Path(__file__).resolve().parents[3] / 'params'


@pytest.mark.parametrize('name', sorted(FILES))
def test_the_committed_file_is_what_the_declarations_write(name):
    # Fails when a default or a description changes and the file was not written again
    # (python -m fql_policy.params_files params).
    assert (PARAMS_DIR / name).read_text() == text(name)


def test_a_long_description_wraps_under_the_comment_column():
    lines = entry('memory_clear_margin_m', 0.05, 'word ' * 30)
    assert lines[0].startswith('    memory_clear_margin_m: 0.05 # word')
    assert all(line.startswith(' ' * 30 + '# word') for line in lines[1:])
    assert max(map(len, lines)) <= 92
    assert ' '.join(line.split('# ', 1)[1] for line in lines).split() == ['word'] * 30
