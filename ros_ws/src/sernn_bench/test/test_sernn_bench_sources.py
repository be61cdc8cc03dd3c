"""colcon test of this package: flake8 and docstrings (pep257 D100-D101)."""

from pathlib import Path

from sernn_node_common.package_checks import flake8_report, missing_docstrings

PACKAGE = Path(__file__).resolve().parents[1]


def test_flake8():
    assert flake8_report(PACKAGE) == ''


def test_modules_and_classes_have_docstrings():
    assert missing_docstrings(PACKAGE) == []
