"""sernn-bench batch: the table's ratios are what they say; the goals are judged on the rows."""

from sernn_bench.batch_bench import goals, table

ROWS = [{'size': 10, 'single': 400.0, 'batched': 1000.0, 'loop': 1500.0,
         'batched_numba': 2000.0, 'loop_numba': 3000.0},
        {'size': 1000, 'single': 500.0, 'batched': 20000.0, 'loop': 40000.0,
         'batched_numba': None, 'loop_numba': None}]


def test_ratio_is_batched_end_to_end_over_the_single_run_beside_it():
    lines = table(ROWS, 1.0, 'default').splitlines()
    assert lines[-2].split() == ['10', '1000', '1500', '2000', '3000', '400', '2.5', '5.0']
    assert lines[-1].split() == ['1000', '20000', '40000', '-', '-', '500', '40.0', '-']


def test_goals_not_reached_with_the_numbers_and_reached_when_met():
    text = goals(ROWS)
    assert text[0] == 'goal single run >= 10000 samples/s: 450 (not reached)'
    assert text[1].startswith('goal batched >= 1000000 samples/s over 1000 runs: 20000 end '
                              'to end, 40000 loop only (not reached)')
    met = [dict(ROWS[1], single=20000.0, batched=2e6)]
    assert goals(met)[0].endswith('(reached)') and goals(met)[1].endswith('(reached)')
