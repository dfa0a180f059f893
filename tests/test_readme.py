"""The README's examples run as written: every ```python block executes, and
the C++ block compiles warning-free inside a main() and plans."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README.read_text(), flags=re.S)


def test_python_examples_run(capsys, tmp_path: Path, monkeypatch) -> None:
    found = blocks("python")
    assert found, "the README has no Python example"
    monkeypatch.chdir(tmp_path)
    # Files the examples read are made by the README's own `python -c ...` lines.
    for shell in blocks("bash"):
        for line in shell.splitlines():
            if line.startswith("python -c "):
                command = line.split("#")[0].strip()
                code = re.match(r'python -c "(.*)"$', command).group(1)
                subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path)
    namespace: dict = {}  # a reader runs the blocks in order, in one session
    for code in found:
        exec(compile(code, str(README), "exec"), namespace)
    out = capsys.readouterr().out
    assert "found" in out and "of A*'s nodes" in out


def test_cpp_example_compiles_and_runs(tmp_path: Path, cxx_command: list[str]) -> None:
    (code,) = blocks("cpp")
    include, body = [], []
    for line in code.splitlines():
        (include if line.startswith("#include") else body).append(line)
    source = tmp_path / "readme.cpp"
    source.write_text("\n".join(include + ["#include <cstdio>", "int main() {"] + body +
                                ['  return r && a ? 0 : 1;', "}"]) + "\n")
    exe = tmp_path / "readme"
    build = subprocess.run([*cxx_command, str(source), "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.startswith("cost "), run.stdout + run.stderr
