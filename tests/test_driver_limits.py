"""A gait the calibration cannot reach is clamped and warned about, not sent past a limit."""

import pytest

pytestmark = pytest.mark.ros


def test_an_unreachable_gait_is_clamped_with_a_warning(launch, tmp_path):
    driver = launch('cr6_driver', 'driver', '-p', f'port:={tmp_path / "unplugged"}',
                    '-p', 'lift_m:=0.1')
    driver.wait_output('out of reach or past a joint limit; clamped')
    driver.wait_output('down')  # and an unplugged port is a warning, not a crash
    assert driver.popen.poll() is None
