"""ThrottledLog: one message per key and period, the dropped ones counted in the next."""

from sernn_node_common.throttled_log import ThrottledLog


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class FakeLogger:
    def __init__(self):
        self.lines = []

    def warn(self, text):
        self.lines.append(('warn', text))

    def info(self, text):
        self.lines.append(('info', text))


def test_a_flood_logs_once_per_period_and_counts_what_it_dropped():
    clock, logger = FakeClock(), FakeLogger()
    log = ThrottledLog(logger, period=1.0, clock=clock)
    for i in range(1000):                   # 1000 rejections within 0.999 s
        clock.t = 100.0 + i * 0.000999
        log.warn('states', f'rejected {i}')
    assert logger.lines == [('warn', 'rejected 0')]
    clock.t = 101.0                         # one period after the first: due again
    log.warn('states', 'rejected 1000')
    assert logger.lines[-1] == ('warn', 'rejected 1000 [999 more like it since the last]')
    clock.t = 101.5
    log.warn('states', 'rejected 1001')     # within the new period: dropped
    clock.t = 102.0
    log.warn('states', 'rejected 1002')
    assert logger.lines[-1] == ('warn', 'rejected 1002 [1 more like it since the last]')
    assert len(logger.lines) == 3


def test_keys_are_throttled_apart_and_info_is_info():
    clock, logger = FakeClock(), FakeLogger()
    log = ThrottledLog(logger, period=5.0, clock=clock)
    log.warn('states', 'a')
    log.warn('snapshots', 'b')              # another key: its own period
    log.info('waiting', 'c')
    clock.t += 4.9
    log.warn('states', 'a again')           # 4.9 s < 5 s
    assert logger.lines == [('warn', 'a'), ('warn', 'b'), ('info', 'c')]
    clock.t += 0.1
    log.warn('states', 'a at 5 s')
    assert logger.lines[-1] == ('warn', 'a at 5 s [1 more like it since the last]')
