"""The source checks each package's ``test/`` runs under ``colcon test``.

pytest equivalents of ``ament_flake8`` and ``ament_pep257``: :func:`flake8_report`
runs flake8 (the repository's ``.flake8``/``setup.cfg`` settings: 99 columns)
over a package, :func:`missing_docstrings` lists the modules and public
classes without a docstring (pep257 D100, D101).
"""

import ast
import subprocess
import sys
from pathlib import Path


def flake8_report(package_dir):
    """flake8's findings over ``package_dir`` ('' when there are none)."""
    result = subprocess.run([sys.executable, '-m', 'flake8', '--max-line-length', '99', '.'],
                            cwd=package_dir, capture_output=True, text=True, timeout=300)
    return (result.stdout + result.stderr).strip()


def missing_docstrings(package_dir):
    """``path:line name`` of each module and public class without a docstring."""
    missing = []
    for path in sorted(Path(package_dir).rglob('*.py')):
        if path.name == 'setup.py' or 'test' in path.relative_to(package_dir).parts[:1]:
            continue
        tree = ast.parse(path.read_text(), str(path))
        if not ast.get_docstring(tree) and path.name != '__init__.py':
            missing.append(f'{path}:1 module')
        missing += [f'{path}:{node.lineno} {node.name}' for node in ast.walk(tree)
                    if isinstance(node, ast.ClassDef) and not node.name.startswith('_')
                    and not ast.get_docstring(node)]
    return missing
