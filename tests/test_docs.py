"""The documents' commands work as written: every command line in README.md and docs/*.md is
parsed by the command line's own parser (its options and choices exist); the quick ones run,
on a short record standing in for the documents' data files; synopsis lines name only
options that exist; the scripts and make targets they name exist; no path of one machine
appears in any document."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from govjax.cli.app import build_parser

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
PREFIXES = ("govjax ", ".venv/bin/govjax ")


def _blocks(text: str):
    """The lines of every fenced code block."""
    out, inside = [], False
    for line in text.splitlines():
        if line.strip().startswith("```"):
            inside = not inside
            continue
        if inside:
            out.append(line)
    return out


def _strip_comment(line: str) -> str:
    return re.sub(r"\s+#\s.*$", "", line).strip()


def _commands():
    """(document, line) of every govjax command line in a code block, and of every inline
    `govjax ...` span in the prose (a mention: its command and options must exist; marked
    with a leading "`")."""
    found = []
    for doc in DOCS:
        text = doc.read_text()
        for line in _blocks(text):
            line = _strip_comment(line.strip())
            if line.startswith(PREFIXES):
                found.append((doc.name, line))
        for span in re.findall(r"`((?:\.venv/bin/)?govjax [^`]+)`", text):
            found.append((doc.name, "`" + span))
    return found


COMMANDS = _commands()


def _is_output(line: str) -> bool:
    """A line that is a command's output quoted in a document (``govjax simulate: error:``)."""
    words = line.split()
    return len(words) > 1 and (words[1].endswith(":") or words[0].endswith(":"))


def _is_synopsis(line: str) -> bool:
    return line.startswith("`") or any(c in line for c in "[]|") or "..." in line \
        or bool(re.search(r"\b[A-Z]{2,}\b", line))


def _argv(line: str):
    words = shlex.split(line.lstrip("`"))
    return words[1:] if words[0].endswith("govjax") else words


def _subparser(argv):
    """The subcommand's parser, and the rest of the words."""
    ap = build_parser()
    sub = next(a for a in ap._actions if a.dest == "command")
    p = sub.choices[argv[0]]
    rest = argv[1:]
    if argv[0] in ("data", "plant") and rest and rest[0] in ("inspect", "show"):
        p = next(a for a in p._actions if a.dest and "command" in a.dest).choices[rest[0]] \
            if any(a.dest and "command" in a.dest for a in p._actions) else p
    return p, rest


def test_the_documents_have_commands():
    assert len(COMMANDS) > 40
    assert any(d == "README.md" for d, _ in COMMANDS)


@pytest.mark.parametrize("doc,line", COMMANDS, ids=[f"{d}:{c[:60]}" for d, c in COMMANDS])
def test_every_documented_command_parses(doc, line):
    """Each command line is parsed by ``govjax``'s own parser: its command, options and
    choices exist (a synopsis line's options, each, exist)."""
    if _is_output(line):
        return
    argv = _argv(line.replace("$W", "week.csv.gz"))
    if not argv or argv[0].startswith("-"):
        return
    if _is_synopsis(line):
        p, _ = _subparser(argv)
        known = {s for a in p._actions for s in a.option_strings}
        flags = [w.split("=")[0] for w in re.findall(r"--[a-z][a-z0-9-]*", line)]
        unknown = [f for f in flags if f not in known]
        assert not unknown, f"{doc}: {line!r} names options {unknown} that {argv[0]} lacks"
        return
    try:
        build_parser().parse_args(argv)
    except SystemExit as e:
        pytest.fail(f"{doc}: {line!r} does not parse (exit {e.code})")


SCRIPT = re.compile(r"(?:PYTHONPATH=\S+\s+)?(?:\.venv/bin/)?python3?\s+((?:experiments|benchmarks|"
                    r"notebooks)/[\w/]+\.py)")


def _scripts():
    out = set()
    for doc in DOCS:
        for m in SCRIPT.finditer(doc.read_text()):
            out.add((doc.name, m.group(1)))
    return sorted(out)


@pytest.mark.parametrize("doc,script", _scripts())
def test_every_documented_script_exists_and_says_how_to_run_it(doc, script):
    path = ROOT / script
    assert path.exists(), f"{doc} names {script}, which does not exist"
    head = path.read_text()[:3000]
    assert f"python {script}" in head or f"python3 {script}" in head or "Run:" in head \
        or "usage" in head.lower(), f"{script}'s docstring does not say how to run it"


def test_every_documented_make_target_exists():
    targets = set(re.findall(r"^([a-z][\w-]*):", (ROOT / "Makefile").read_text(), re.M))
    named = set()
    for doc in DOCS:
        named |= set(re.findall(r"`make ([a-z][\w-]*)", doc.read_text()))
        named |= {ln.split()[1] for ln in _blocks(doc.read_text()) + doc.read_text().splitlines()[:3]
                  if ln.startswith("make ") and len(ln.split()) > 1}
    assert named and named <= targets, f"make targets named but missing: {named - targets}"


def test_no_document_names_a_path_of_one_machine():
    bad = []
    for doc in DOCS + [ROOT / "benchmarks" / "README.md"]:
        for i, line in enumerate(doc.read_text().splitlines(), 1):
            if re.search(r"(/work/|/root/|/home/\w+/|C:\\\\Users)", line):
                bad.append(f"{doc.name}:{i}: {line.strip()[:80]}")
    assert not bad, "\n".join(bad)


# ------------------------------------------------------------------ the quick ones, run
QUICK = ("simulate", "spectrum", "trace", "data", "plant", "fcr", "reproduce")
"""Commands that run in seconds on a short record (the others are parsed above)."""


@pytest.fixture(scope="module")
def short_week(tmp_path_factory, shared_week):
    """Two hours of the shared week from 2015-01-02 00:00, as the documents' data file."""
    rec = shared_week.slice("2015-01-02 00:00", "2015-01-02 02:00")
    p = tmp_path_factory.mktemp("docs") / "week.csv"
    import pandas as pd

    t = rec.start + pd.to_timedelta(rec.time_s(), unit="s")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%d %H:%M:%S"),
                  "frequency_hz": rec.hz}).to_csv(p, index=False)
    return p


def _runnable():
    out = []
    for doc, line in COMMANDS:
        if _is_output(line) or _is_synopsis(line):
            continue
        argv = _argv(line)
        if argv and argv[0] in QUICK and "--paper-tables" not in argv and "--grad" not in argv:
            out.append((doc, line))
    return out


@pytest.mark.parametrize("doc,line", _runnable(), ids=[f"{d}:{c[:50]}" for d, c in _runnable()])
def test_quick_documented_commands_run(doc, line, short_week, tmp_path):
    """Run as written, with the documents' data file (week.csv.gz, $W, the shared week) a two
    hour record, and every output path in a fresh folder."""
    data_names = {"week.csv.gz", "$W", "PATH", "FILE", "frequency.csv", "FREQ_FILE",
                  "../shared/data/nordic_2015-01-01_to_07_statnett_1s.csv.gz"}
    argv = []
    for w in _argv(line):
        if w in data_names:
            w = str(short_week)
        elif w.endswith((".png", ".json", ".csv", ".toml", ".md")) or w.endswith("/") or \
                w in ("results/", "DIR"):
            if w.endswith(".toml") and (ROOT / w).exists():
                w = str(ROOT / w)
            elif w.endswith(".toml"):
                pytest.skip(f"needs the plant file {w} that another documented command writes")
            else:
                w = str(tmp_path / Path(w.rstrip("/")).name)
        argv.append(w)
    if "--start" in argv and argv[argv.index("--start") + 1].startswith("2015-01-02") is False:
        pytest.skip("a period outside the two hours that stand in for the week")
    if "--at" in argv:
        argv[argv.index("--at") + 1] = "600"
    r = subprocess.run([sys.executable, "-m", "govjax.cli", *argv, "--no-progress"],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode in (0, 3), f"{doc}: {line!r} -> exit {r.returncode}: {r.stderr[-500:]}"
