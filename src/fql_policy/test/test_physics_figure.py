from fql_policy.physics_figure import main


def test_it_draws_the_physics_walk_as_a_gif(tmp_path, capsys):
    out = tmp_path / 'walk.gif'
    main([str(out), '--cycles', '2', '--map-family', 'rooms'])
    assert out.read_bytes()[:3] == b'GIF'
    assert '(8 frames)' in capsys.readouterr().out  # 2 cycles of 4 phases
