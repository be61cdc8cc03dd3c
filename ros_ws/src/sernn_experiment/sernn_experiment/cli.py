"""``sernn-experiment``: one command for the bag tools, the experiment runner and the sweep.

Subcommands::

    sernn-experiment record -o BAG_DIR TOPIC [TOPIC ...] [options]   (= sernn_recorder)
    sernn-experiment replay BAG [--rate R | --lockstep] [options]    (= sernn_replay)
    sernn-experiment info BAG                                         (topics, counts, schemas)
    sernn-experiment run SCENARIO [--out DIR] [--seed N] [--duration S] [--force]
                                  (the closed-loop experiment over DDS, recorded, with report)
    sernn-experiment report BAG [--out DIR]       (metrics, plots, report.md from a bag alone)
    sernn-experiment sweep [--seeds N] [--quick] [--out DIR] ...  (in-process chapter-7 sweep)
    sernn-experiment recover BAG NEW_BAG_DIR        (a killed recorder's bag -> a complete bag)

ROS arguments (``--ros-args ...``) are passed through to the node.
"""

import sys

__all__ = ['main']

_USAGE = __doc__


def main(argv=None):
    """Dispatch ``sys.argv[1]`` to the subcommand; return its exit status."""
    argv = list(sys.argv if argv is None else argv)
    if len(argv) < 2 or argv[1] in ('-h', '--help'):
        print(_USAGE)
        return 0 if len(argv) >= 2 else 2
    command, rest = argv[1], argv[2:]
    if command == 'record':
        from sernn_experiment.recorder_node import main as record
        return record(['sernn-experiment record', *rest])
    if command == 'replay':
        from sernn_experiment.replay import main as replay
        return replay(['sernn-experiment replay', *rest])
    if command == 'run':
        from sernn_experiment.runner import main as run
        return run(rest)
    if command == 'report':
        from sernn_experiment.experiment_report import main as report
        return report(rest)
    if command == 'sweep':
        from sernn_experiment.sweep import main as sweep
        return sweep(rest)
    if command == 'info':
        from sernn_experiment.bag_reader import main as info
        return info(rest)
    if command == 'recover':
        if len(rest) != 2:
            print('usage: sernn-experiment recover BAG NEW_BAG_DIR', file=sys.stderr)
            return 2
        from sernn_experiment.bag_writer import recover
        metadata = recover(*rest)
        print(f"sernn-experiment: recovered {metadata['message_count']} messages into {rest[1]}")
        return 0
    print(f'sernn-experiment: unknown command {command!r}\n{_USAGE}', file=sys.stderr)
    return 2


if __name__ == '__main__':
    sys.exit(main())
