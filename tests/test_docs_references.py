"""Every ``docs/*.md`` page that the code, the tests or the README cite is in the repository."""

from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[1]
CITED = re.compile(r'docs/[A-Za-z0-9_./-]+?\.md')


def cited_pages():
    files = [ROOT / 'README.md', *sorted((ROOT / 'docs').rglob('*.md')),
             *sorted((ROOT / 'tests').glob('*.py')),
             *sorted(p for p in (ROOT / 'ros_ws' / 'src').rglob('*.py')
                     if not {'build', 'install', 'log'} & set(p.parts))]
    pages = {}
    for path in files:
        if path == Path(__file__).resolve():
            continue                        # this file names the pages it expects
        for match in CITED.findall(path.read_text(errors='replace')):
            pages.setdefault(match, set()).add(str(path.relative_to(ROOT)))
    return pages


def test_every_cited_docs_page_exists():
    pages = cited_pages()
    # the three pages that replace the out-of-tree spec are cited somewhere
    assert {'docs/method.md', 'docs/arm_model.md', 'docs/benchmark_plants.md'} <= set(pages)
    missing = {page: sorted(where) for page, where in pages.items() if not (ROOT / page).is_file()}
    assert not missing, f'cited but not in the repository: {missing}'
