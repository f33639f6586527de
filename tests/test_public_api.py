"""Meta-tests of the library's public functions (as python-control has them): each documents
every one of its parameters, and refuses a keyword it does not know (no silent ``**kwargs``;
where a function forwards keywords, a wrong one still raises TypeError)."""

import importlib
import inspect

import numpy as np
import pytest

import govjax

PUBLIC_MODULES = (
    "govjax.sim.study", "govjax.sim.drivers", "govjax.sim.batch", "govjax.sim.parallel",
    "govjax.sim.sensitivity", "govjax.sim.cost", "govjax.data.reading", "govjax.data.readers",
    "govjax.data.gvo", "govjax.model.plant", "govjax.model.linear",
    "govjax.analysis.tuning.tuner", "govjax.analysis.pareto", "govjax.analysis.dominance",
    "govjax.analysis.calibrate",
    "govjax.analysis.alignment", "govjax.analysis.gvo", "govjax.analysis.fcr.assessment",
    "govjax.paper.reproduce",
)
"""The modules whose public functions (and the public methods of their public classes) form
the library's entry points."""

FORWARDING = {
    # function: a call with an unknown keyword that must raise TypeError
    "Study.settings": lambda st: st.settings(bogus=1.0),
    "Study.with_numerics": lambda st: st.with_numerics(bogus=1.0),
    "Study.gradients": lambda st: st.gradients(bogus=1.0),
    "with_overrides": lambda st: govjax.model.plant.with_overrides(st.plant, bogus=1.0),
    "read_gvo": lambda st: __import__("govjax.data.gvo", fromlist=["read_gvo"]).read_gvo(
        "no-such-file.csv", bogus=1.0),
    "paper_summary": lambda st: __import__(
        "govjax.analysis.fcr.assessment", fromlist=["paper_summary"]).paper_summary(bogus=1.0),
}


def _public():
    out = []
    for name in PUBLIC_MODULES:
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if attr.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj):
                out.append((f"{name}.{attr}", obj))
            elif inspect.isclass(obj) and not issubclass(obj, BaseException):
                for m, f in vars(obj).items():
                    if not m.startswith("_") and inspect.isfunction(f):
                        out.append((f"{name}.{attr}.{m}", f))
    return out


PUBLIC = _public()


def _undocumented(fn) -> list:
    doc = inspect.getdoc(fn) or ""
    params = [p for p in inspect.signature(fn).parameters.values()
              if p.name not in ("self", "cls") and not p.name.startswith("_")]
    if not doc:
        return ["(no docstring)"]
    # a parameter is documented when the docstring names it: ``name``, or the word itself
    return [p.name for p in params if f"``{p.name}``" not in doc and p.name not in doc]


def test_there_are_public_functions_to_check():
    names = [n for n, _ in PUBLIC]
    assert "govjax.sim.study.Study.simulate" in names and "govjax.sim.study.simulate" in names
    assert len(PUBLIC) > 60


@pytest.mark.parametrize("name,fn", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_every_public_function_documents_its_parameters(name, fn):
    missing = _undocumented(fn)
    assert not missing, f"{name} does not document {missing}"


@pytest.mark.parametrize("name,fn", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_every_public_function_refuses_unknown_keywords(name, fn):
    """No ``**kwargs`` that would swallow a misspelt keyword, except the forwarding ones
    below, which are each called with one."""
    var_kw = [p.name for p in inspect.signature(fn).parameters.values()
              if p.kind is inspect.Parameter.VAR_KEYWORD]
    if var_kw:
        short = ".".join(name.split(".")[-2:]) if "Study" in name else name.split(".")[-1]
        assert short in FORWARDING, f"{name} takes **{var_kw[0]} without a check here"


@pytest.mark.parametrize("what", sorted(FORWARDING))
def test_forwarding_functions_refuse_unknown_keywords(what):
    st = govjax.Study(0.0003 * np.sin(np.arange(301.0) / 9))
    with pytest.raises(TypeError):
        FORWARDING[what](st)


def test_a_public_entry_refuses_a_misspelt_keyword():
    df = 0.0003 * np.sin(np.arange(301.0) / 9)
    with pytest.raises(TypeError, match="temprature"):
        govjax.simulate(df, temprature=1e-6)
    with pytest.raises(TypeError, match="mech"):
        govjax.Study(df).simulate(mech=govjax.Mechanics())
