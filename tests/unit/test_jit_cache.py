"""The compiled-loop cache is keyed by the sources of every module with compiled code
(pulph/jit.py): Numba checks a cached loop against its own file only, so a change of a
kernel in another file would otherwise leave the old kernel inlined in cached loops."""

import shutil
from pathlib import Path

import numba

from pulph import jit


def _copy_of_pulph(tmp_path):
    dest = tmp_path / "pulph"
    shutil.copytree(jit.PACKAGE, dest, ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def test_the_key_changes_with_a_kernel_module_and_not_with_other_code(tmp_path):
    pkg = _copy_of_pulph(tmp_path)
    key = jit.source_key(pkg)
    assert key == jit.source_key(jit.PACKAGE)  # the copy is the same code
    kernel = pkg / "physics" / "kernel.py"
    kernel.write_text(kernel.read_text() + "\n# changed\n")
    changed = jit.source_key(pkg)
    assert changed != key
    cli = pkg / "cli.py"  # no compiled code in it
    assert b"from pulph.jit import" not in cli.read_bytes()
    cli.write_text(cli.read_text() + "\n# changed\n")
    assert jit.source_key(pkg) == changed


def test_the_loops_are_cached_under_the_key():
    if not jit.CACHE:
        return  # PULPH_JIT_CACHE=0: nothing is cached
    assert Path(numba.config.CACHE_DIR).name == f"pulph-{jit.source_key()}"
