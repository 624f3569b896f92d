"""The public API's docstrings: their Examples run, and their Parameters sections document
every parameter of the signature (numpydoc).

(a) Every example in the modules that define the core public objects runs as a doctest with
    its module's globals, and each of those objects has an Examples section with examples.
(b) Every public function and class of ``boundfit.__all__`` and ``boundfit.interval.__all__``
    that takes parameters has a "Parameters" section naming exactly the parameters of its
    ``inspect.signature``, in order (``*args`` and ``**kwargs`` written so); the public
    methods of FeasibleSet and IntervalArray likewise.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import re

import pytest

import boundfit
import boundfit.interval

# (a) The modules whose examples run, and the objects in them that must have examples.
EXAMPLE_MODULES = {
    "boundfit.estimate.feasible": ["feasible_set"],
    "boundfit.estimate.data": ["Data"],
    "boundfit.expr.model": ["model"],
    "boundfit.paving.result": ["FeasibleSet", "FeasibleSet.contains", "FeasibleSet.hull",
                               "FeasibleSet.volume", "FeasibleSet.components",
                               "FeasibleSet.predict", "FeasibleSet.save", "FeasibleSet.plot"],
    "boundfit.interval.array": ["interval", "IntervalArray", "IntervalArray.contains",
                                "IntervalArray.sum", "IntervalArray.reshape", "empty",
                                "entire", "as_interval"],
    "boundfit.interval.arithmetic": ["add", "sub", "neg", "mul", "div", "div_extended",
                                     "recip"],
    "boundfit.interval.elementary": ["abs", "sqr", "sqrt", "exp", "log", "pown", "pow"],
    "boundfit.interval.trig": ["sin", "cos", "tan", "atan"],
    "boundfit.interval.setops": ["hull", "intersect", "minimum", "maximum", "subset",
                                 "interior", "disjoint", "equal"],
    "boundfit.interval.linalg": ["matmul", "dot"],
    "boundfit.interval.summation": ["sum"],
    "boundfit.interval.combine": ["concatenate", "stack", "where"],
    "boundfit.interval.convert": ["enclose"],
    "boundfit.interval.reverse": ["sqr_rev", "abs_rev", "pown_rev", "sqrt_rev", "exp_rev",
                                  "log_rev", "atan_rev", "sin_rev", "cos_rev", "tan_rev",
                                  "mul_rev", "mul_rev_to_pair", "pow_rev1", "pow_rev2"],
    "boundfit.interval.hyperbolic": ["sinh", "cosh", "tanh", "sinh_rev", "cosh_rev",
                                     "tanh_rev"],
    "boundfit.interval.atan2": ["atan2", "atan2_rev"],
    "boundfit.expr.functions": ["pown"],
    "boundfit.estimate.global_lsq": ["global_lsq"],
}

# Doctests compare text; only the time of a run is elided (with ELLIPSIS where it is shown).
OPTIONS = doctest.NORMALIZE_WHITESPACE

SECTION = re.compile(r"^([A-Z][A-Za-z ]*)\n-{3,}\n", re.MULTILINE)


# --- (a) the examples run ---------------------------------------------------------------

def _module_doctests() -> list[doctest.DocTest]:
    """Every docstring with examples in EXAMPLE_MODULES, each with its module's globals."""
    finder = doctest.DocTestFinder()
    tests = []
    for name in EXAMPLE_MODULES:
        tests += [t for t in finder.find(importlib.import_module(name)) if t.examples]
    return sorted(tests, key=lambda t: t.name)


DOCTESTS = _module_doctests()


@pytest.mark.parametrize("test", DOCTESTS, ids=[t.name for t in DOCTESTS])
def test_examples_run(test: doctest.DocTest):
    report: list[str] = []
    runner = doctest.DocTestRunner(optionflags=OPTIONS)
    result = runner.run(test, out=report.append, clear_globs=True)
    assert result.failed == 0, "".join(report)
    assert result.attempted == len(test.examples)


@pytest.mark.parametrize("qualname", [f"{m}.{o}" for m, objs in EXAMPLE_MODULES.items()
                                      for o in objs])
def test_objects_have_examples(qualname: str):
    obj = _resolve(qualname)
    assert "Examples" in sections(inspect.getdoc(obj) or ""), f"{qualname} has no Examples"
    examples = doctest.DocTestParser().get_examples(inspect.getdoc(obj) or "")
    assert examples, f"{qualname}'s Examples section holds no >>> example"
    assert qualname in {t.name for t in DOCTESTS}       # and test_examples_run runs them


def _resolve(qualname: str):
    """The object named module.qualified.name, with the module the longest importable
    prefix in EXAMPLE_MODULES."""
    module = max((m for m in EXAMPLE_MODULES if qualname.startswith(m + ".")), key=len)
    obj = importlib.import_module(module)
    for part in qualname[len(module) + 1:].split("."):
        obj = getattr(obj, part)
    return obj


# --- (b) every parameter is documented --------------------------------------------------

def sections(doc: str) -> dict[str, str]:
    """A cleaned numpydoc docstring's sections: title -> body (the text up to the next
    underlined title)."""
    heads = list(SECTION.finditer(doc))
    return {h.group(1): doc[h.end():heads[i + 1].start() if i + 1 < len(heads) else None]
            for i, h in enumerate(heads)}


def documented_parameters(doc: str) -> list[str]:
    """The names a Parameters section documents, in order: its unindented lines are
    ``name : type``, ``name`` or ``a, b : type`` (``*args``, ``**kwargs`` with stars)."""
    body = sections(doc).get("Parameters", "")
    names = []
    for line in body.splitlines():
        if line.strip() and not line[0].isspace():
            names += [n.strip() for n in line.split(" : ")[0].split(",")]
    return names


def signature_names(obj) -> list[str]:
    """The parameters of obj's signature as numpydoc writes them."""
    stars = {inspect.Parameter.VAR_POSITIONAL: "*", inspect.Parameter.VAR_KEYWORD: "**"}
    return [stars.get(p.kind, "") + p.name for p in inspect.signature(obj).parameters.values()]


def docstring_of(obj) -> str:
    """obj's docstring; for a class, with that of its own ``__init__`` (numpydoc allows the
    Parameters in either)."""
    docs = [inspect.getdoc(obj) or ""]
    if inspect.isclass(obj) and "__init__" in vars(obj):
        docs.append(inspect.cleandoc(vars(obj)["__init__"].__doc__ or ""))
    return "\n\n".join(docs)


def _takes_parameters(obj) -> bool:
    """Whether obj is a function or class with parameters to document; exception classes
    that keep the built-in exceptions' ``(*args)`` (a message) have none of their own."""
    if inspect.isclass(obj) and issubclass(obj, BaseException) and not any(
            "__init__" in vars(k) for k in obj.__mro__ if k.__module__ != "builtins"):
        return False
    return bool(signature_names(obj))


def _public() -> list[tuple[str, object]]:
    """(full name, object) of every public function and class with parameters."""
    found = []
    for module in (boundfit, boundfit.interval):
        for name in module.__all__:
            obj = getattr(module, name)
            if (inspect.isclass(obj) or callable(obj)) and not inspect.ismodule(obj) \
                    and _takes_parameters(obj):
                found.append((f"{module.__name__}.{name}", obj))
    return found


def _methods() -> list[tuple[str, object]]:
    """(full name, method) of the public methods with parameters of FeasibleSet and
    IntervalArray (properties and dunders aside)."""
    found = []
    for cls in (boundfit.FeasibleSet, boundfit.interval.IntervalArray):
        for name, member in vars(cls).items():
            func = member.__func__ if isinstance(member, classmethod) else member
            if name.startswith("_") or not inspect.isfunction(func):
                continue
            method = getattr(cls, name)
            if signature_names(method)[int(not isinstance(member, classmethod)):]:
                found.append((f"{cls.__module__}.{cls.__qualname__}.{name}", method))
    return found


def _cases():
    for name, obj in _public() + _methods():
        yield pytest.param(name, obj, id=name)


@pytest.mark.parametrize(("name", "obj"), list(_cases()))
def test_parameters_documented(name: str, obj):
    expected = signature_names(obj)
    if inspect.isfunction(obj) and expected[:1] == ["self"]:
        expected = expected[1:]                      # a method looked up on its class
    documented = documented_parameters(docstring_of(obj))
    missing = [p for p in expected if p not in documented]
    unknown = [p for p in documented if p not in expected]
    assert not missing, f"{name}: Parameters does not document {missing}"
    assert not unknown, f"{name}: Parameters documents {unknown}, not in {expected}"
    assert documented == expected, f"{name}: Parameters in the order {documented}, " \
                                   f"not the signature's {expected}"


def test_parameter_parser():
    """The Parameters parser on the forms numpydoc allows, and on what is not a section."""
    doc = inspect.cleandoc("""Summary.

        Parameters
        ----------
        a : int
            The first.
        b, c : float, optional
            Two more.
        *shape
            Lengths.
        **kw : dict
            Options : with a colon.

        Returns
        -------
        int
            Not a parameter.
        """)
    assert documented_parameters(doc) == ["a", "b", "c", "*shape", "**kw"]
    assert documented_parameters("Summary.\n\nParameters: a, b.") == []
    assert signature_names(lambda a, *b, c=1, **d: 0) == ["a", "*b", "c", "**d"]
