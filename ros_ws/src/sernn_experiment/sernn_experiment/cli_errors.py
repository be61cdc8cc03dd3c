"""How the ``sernn-experiment`` commands fail: one line on stderr, exit 2 for bad input.

Bad input (a scenario key or value, a command-line value, a file that is not
a bag, a folder that is not the command's to replace) is reported as one
line that names the file, key or value and what is allowed, with exit
status 2. Any other failure (a bug) is one line with exit status 1. The
traceback is printed only with ``--debug``.
"""

import argparse
import sys

from mcap.exceptions import McapError
import yaml

__all__ = ['CommandParser', 'InputError', 'INPUT_ERRORS', 'non_negative_int',
           'one_line', 'positive_float', 'positive_int', 'run_command', 'split_debug']


class InputError(ValueError):
    """Bad input of a command; the message names the culprit and what is allowed."""


#: Exceptions that mean bad input (exit 2); the validators of the configs
#: raise ``ValueError`` naming key, value and what is allowed.
INPUT_ERRORS = (ValueError, OSError, yaml.YAMLError, McapError)


class CommandParser(argparse.ArgumentParser):
    """``ArgumentParser`` whose errors are :class:`InputError` (one line), not usage + exit."""

    def error(self, message):
        raise InputError(f'{message} (see {self.prog} --help)')


def positive_float(text):
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        value = float('nan')
    if not 0 < value < float('inf'):
        raise argparse.ArgumentTypeError(f'{text!r} is not allowed; expected a number > 0')
    return value


def positive_int(text):
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f'{text!r} is not allowed; expected an integer >= 1')
    return value


def non_negative_int(text):
    """argparse type: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f'{text!r} is not allowed; expected an integer >= 0')
    return value


def one_line(error):
    """The message of ``error`` on one line (YAML errors keep their position)."""
    if isinstance(error, yaml.MarkedYAMLError) and error.problem_mark is not None:
        mark = error.problem_mark
        text = (f'not valid YAML: {error.problem} (line {mark.line + 1}, column '
                f'{mark.column + 1} of {mark.name})')
    else:
        text = str(error) or type(error).__name__
    return ' '.join(text.split())


def split_debug(args):
    """``(args without --debug, whether it was given)``; ROS arguments are left alone."""
    args = list(args)
    end = args.index('--ros-args') if '--ros-args' in args else len(args)
    head = args[:end]
    return [a for a in head if a != '--debug'] + args[end:], '--debug' in head


def run_command(prog, function, argv, debug=False, stream=None):
    """Call ``function(argv)``; turn an exception into one line and an exit status.

    Returns
    -------
    int
        ``function``'s status; 2 for bad input (:data:`INPUT_ERRORS`), 1 for
        any other exception, 130 on Ctrl-C.
    """
    stream = sys.stderr if stream is None else stream
    try:
        return function(argv)
    except KeyboardInterrupt:
        if debug:
            raise
        print(f'{prog}: interrupted', file=stream)
        return 130
    except INPUT_ERRORS as error:
        if debug:
            raise
        print(f'{prog}: error: {one_line(error)}', file=stream)
        return 2
    except Exception as error:   # a bug: still one line; --debug shows where
        if debug:
            raise
        print(f'{prog}: internal error: {type(error).__name__}: {one_line(error)} '
              '(rerun with --debug for the traceback)', file=stream)
        return 1
