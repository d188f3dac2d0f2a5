import subprocess
import sys
import textwrap

from fql_policy import compile_ahead, train_batch

SMALL = ['--world', 'shapes', '--sonar-preset', 'hc_sr04', '--motion', 'continuous',
         '--map-family', 'indoor', '--new-map-each-episode', '--sonar-box', '--agents', '3',
         '--episodes', '3', '--steps-per-episode', '20', '--validate-episodes', '10',
         '--validate-steps', '30']

# In a process of its own, whose dispatchers hold only the kernels it loaded: after
# compile_ahead, which of the job's kernels the job still had to load or compile.
LEFT_FOR_THE_JOB = textwrap.dedent('''
    import sys
    from numba.core.registry import CPUDispatcher
    from fql_policy import compile_ahead, train_batch

    def loaded():
        found = set()
        for name, module in list(sys.modules.items()):
            if name.startswith(('fql_', 'cr6_')):
                for value in vars(module).values():
                    for d in value.values() if isinstance(value, dict) else [value]:
                        if isinstance(d, CPUDispatcher):
                            found |= {(d.py_func.__module__, d.py_func.__qualname__, str(s))
                                      for s in d.signatures}
        return found

    argv = sys.argv[1:]
    compile_ahead.main(argv)
    before = loaded()
    compile_ahead.start = lambda argv: None
    train_batch.main(argv)
    for module, name, _ in sorted(loaded() - before):
        print(module, name)
''')


def test_it_runs_the_jobs_code_and_writes_nothing(tmp_path):
    out = tmp_path / 'q.yaml'
    compile_ahead.main([*SMALL, '--out', str(out)])
    assert not out.exists()


def test_the_job_compiles_nothing_but_its_tracing_after_it(tmp_path):
    run = subprocess.run([sys.executable, '-c', LEFT_FOR_THE_JOB, *SMALL,
                          '--out', str(tmp_path / 'q.yaml')],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    left = [line for line in run.stdout.splitlines() if not line.startswith(('  ', 'agent',
                                                                             'train_batch'))]
    assert left and all(line.startswith('fql_sim.trace ') for line in left), left


def test_train_batch_stops_it_when_done(tmp_path, monkeypatch):
    started = []

    def start(argv):
        started.append(subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(600)']))
        return started[-1]
    monkeypatch.setattr(compile_ahead, 'start', start)
    train_batch.main([*SMALL, '--out', str(tmp_path / 'q.yaml')])
    assert len(started) == 1 and started[0].poll() is not None


def test_a_job_that_cannot_start_it_trains_all_the_same(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, 'executable', str(tmp_path / 'no-python'))
    assert compile_ahead.start(SMALL) is None
    out = tmp_path / 'q.yaml'
    train_batch.main([*SMALL, '--out', str(out)])
    assert out.exists()
