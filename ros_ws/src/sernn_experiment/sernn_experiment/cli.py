"""``sernn-experiment``: one command for the bag tools, the experiment runner and the sweep.

Subcommands::

    sernn-experiment record -o BAG_DIR TOPIC [TOPIC ...] [options]   (= sernn_recorder)
    sernn-experiment replay BAG [--rate R | --lockstep] [--namespace NS] [--to-namespace NS]
                                  [options]                                     (= sernn_replay)
    sernn-experiment info BAG [--namespace NS]                        (topics, counts, schemas)
    sernn-experiment run SCENARIO [--out DIR] [--seed N] [--duration S] [--force]
                                  (the closed-loop experiment over DDS, recorded, with report)
    sernn-experiment report BAG [--out DIR] [--namespace NS]
                                  (metrics, plots, report.md from a bag alone)

A bag recorded under a namespace (``/arm1/joint_states``, ...) is read with
``--namespace /arm1``, or without it where the bag holds that one loop (said
on the console); a bag of several loops needs ``--namespace`` (report).
    sernn-experiment sweep [--seeds N] [--quick] [--out DIR] ...  (in-process chapter-7 sweep)
    sernn-experiment recover BAG NEW_BAG_DIR        (a killed recorder's bag -> a complete bag)

ROS arguments (``--ros-args ...``) are passed through to the node.

Bad input (a scenario key or value, an option value, a file that is not a
bag, a folder that is not the command's to replace) gives one line on
stderr naming the culprit and what is allowed, and exit status 2; any other
error one line and exit 1. ``--debug`` (anywhere before ``--ros-args``)
shows the traceback instead.
"""

import shutil
import sys
from pathlib import Path

from sernn_experiment.cli_errors import InputError, run_command, split_debug

__all__ = ['main']

_USAGE = __doc__


def main(argv=None):
    """Dispatch ``sys.argv[1]`` to the subcommand; return its exit status."""
    argv = list(sys.argv if argv is None else argv)
    rest, debug = split_debug(argv[1:])
    if not rest or rest[0] in ('-h', '--help'):
        print(_USAGE)
        return 0 if rest else 2
    command, rest = rest[0], rest[1:]
    return run_command(f'sernn-experiment {command}',
                       lambda args: _dispatch(command, args), rest, debug=debug)


def recover_command(args):
    """``recover BAG NEW_BAG_DIR``: never into an existing path; no partial bag left."""
    if len(args) != 2:
        raise InputError('expected BAG NEW_BAG_DIR (usage: sernn-experiment recover BAG '
                         'NEW_BAG_DIR)')
    source, output = args
    if Path(output).exists() or Path(output).is_symlink():
        raise InputError(f'{output} exists; expected a new folder (recover never writes '
                         'into an existing path)')
    from sernn_experiment.bag_reader import bag_files
    bag_files(source)                       # a missing or empty bag: refused before writing
    from sernn_experiment.bag_writer import recover
    try:
        metadata = recover(source, output)
    except BaseException:
        if Path(output).is_dir():           # made by this call (it did not exist)
            shutil.rmtree(output)
        raise
    print(f"sernn-experiment: recovered {metadata['message_count']} messages into {output}")
    return 0


def _dispatch(command, rest):
    if command == 'record':
        from sernn_experiment.recorder_node import record_command
        return record_command(['sernn-experiment record', *rest])
    if command == 'replay':
        from sernn_experiment.replay import play_command
        return play_command(['sernn-experiment replay', *rest])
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
        return recover_command(rest)
    raise InputError(f'unknown command {command!r}; expected one of record, replay, info, '
                     'run, report, sweep, recover')


if __name__ == '__main__':
    sys.exit(main())
