"""Readable errors for wrong arguments to the C++ core (issue 14).

pybind11 answers a misspelt keyword, a value of the wrong type or a missing argument with
"incompatible function arguments. The following argument types are supported: ..." and the whole
C++ signature, which leaves the user to find the culprit; assigning a read-only property says
"property of 'X' object has no setter" without saying how the value can be changed. ``install``
wraps every pybind11 callable of ``cortexflow._core`` once at import so that these errors name
the function, the argument, what was given and what is allowed (``ArgumentError``), and replaces
the read-only properties by ones whose setter says how to change the value.

The wrappers only catch: a call that succeeds costs one Python frame and nothing else, so the
per-step paths stay as fast as before. The explanation is worked out only after pybind11 has
refused a call, from the signatures pybind11 writes into the docstrings.
"""

import difflib
import functools
import os
import reprlib
import sys
import types
from collections.abc import Mapping

import numpy as np

__all__ = ["ArgumentError", "install"]


class ArgumentError(ValueError, TypeError):
    """A call to the engine with an argument it cannot take.

    A ValueError because the project promises ValueError for bad input; a TypeError because
    pybind11 raised TypeError for the same calls before, so ``except TypeError`` keeps working.
    The original pybind11 error is the ``__cause__``.
    """


# Where a read-only property is better changed some other way than by building a new object.
_READ_ONLY_HINTS = {
    ("LBFluid", "density"): "it is the density field of the lattice, which the fluid evolves; the initial "
                            "density is set at construction: create a new LBFluid(density=...) and attach it "
                            "(system.lb = ...)",
    ("LBFluid", "bulk_viscosity"): "it follows from the bulk relaxation rate, fixed at construction: create a new "
                                   "LBFluid(gamma_bulk=...) and attach it (system.lb = ...)",
    ("LBFluid", "relaxation_time"): "it follows from kinematic_viscosity, tau and agrid, fixed at construction: "
                                    "create a new LBFluid(kinematic_viscosity=...) and attach it (system.lb = ...)",
    ("LBFluid", "boundaries"): "add boundaries with lb.add_boundary(shape) or lb.add_boundary_mask(mask)",
    ("LBFluid", "boundary_mask"): "add boundaries with lb.add_boundary(shape) or lb.add_boundary_mask(mask)",
    ("LBFluid", "shape"): "the lattice shape follows from the box (cf.System(box_l=...)) and agrid",
    ("LBFluid", "attached"): "attach the fluid with system.lb = fluid",
    ("Cell", "mesh"): "a cell keeps the mesh it was added with; add a new cell with "
                      "system.cells.add(mesh, position=...)",
    ("Cell", "reference_positions"): "the stress-free shape is set when the cell is added: "
                                     "system.cells.add(mesh, reference=...)",
    ("Cell", "forces"): "the engine computes the forces; add constant forces with cell.add_force(node_ids, force)",
    ("Cell", "velocities"): "the node velocities are interpolated from the fluid at each step",
    ("Cell", "interactions"): "add an interaction with cell.add(cf.interactions.NeoHookean(shear_modulus=...)) "
                              "and the like",
    ("System", "lb"): "attach a fluid with system.lb = cf.LBFluid(...)",
    ("System", "cells"): "add cells with system.cells.add(mesh, position=...)",
    ("System", "step"): "the integrator counts the steps (system.integrator.run(steps))",
    ("System", "time"): "the integrator advances the time (system.integrator.run(steps))",
}

# What to do with a new object once it is built, after "create a new X(...) instead".
_AFTER_CONSTRUCTION = {"LBFluid": " and attach it (system.lb = ...)"}

# Classes that scripts never create themselves: where their instances come from.
_NO_CONSTRUCTOR_HINTS = {
    "Cell": "cells come from system.cells.add(mesh, position=...)",
}

_OWN_ATTRIBUTE = "_cortexflow_arguments"
_SPECIAL_METHODS_TO_WRAP = {"__init__", "__call__", "__getitem__", "__setitem__", "__contains__"}


def install(module):
    """Wraps the callables and read-only properties of ``module`` (``cortexflow._core``) and of
    its submodules in place; a second call does nothing."""
    if getattr(module, _OWN_ATTRIBUTE, None) is not None:
        return
    registry = _Registry(module)
    setattr(module, _OWN_ATTRIBUTE, registry)
    for submodule in registry.modules:
        for name, value in list(vars(submodule).items()):
            if _is_bound_function(value):
                target = _Target(registry, name, value, kind="function")
                setattr(submodule, name, _wrap_function(value, target))
    for cls in registry.classes:
        _install_class(registry, cls)


def _install_class(registry, cls):
    if "__init_subclass__" not in vars(cls):
        setattr(cls, "__init_subclass__", _subclass_hook(registry, cls))
    for name, value in list(vars(cls).items()):
        if type(value) is property:
            replacement = _property_replacement(registry, cls, name, value)
            if replacement is not None:
                setattr(cls, name, replacement)
            continue
        if name.startswith("__") and name not in _SPECIAL_METHODS_TO_WRAP:
            continue
        if isinstance(value, staticmethod) and _is_bound_function(value.__func__):
            target = _Target(registry, f"{cls.__name__}.{name}", value.__func__, kind="function", owner=cls)
            setattr(cls, name, staticmethod(_wrap_function(value.__func__, target)))
        elif _is_bound_method(value):
            kind = "constructor" if name == "__init__" else "method"
            label = cls.__name__ if kind == "constructor" else f"{cls.__name__}.{name}"
            target = _Target(registry, label, value.__func__, kind=kind, owner=cls)
            setattr(cls, name, _wrap_function(value.__func__, target))
        elif name == "__init__" and isinstance(value, types.WrapperDescriptorType):
            setattr(cls, name, _no_constructor(registry, value))


def _subclass_hook(registry, base):
    """``__init_subclass__`` for a core class: a Python subclass (``cf.LBFluid``) gets the same
    explaining setters for the read-only properties it defines itself."""

    def __init_subclass__(cls, **kwargs):
        super(base, cls).__init_subclass__(**kwargs)
        for name, value in list(vars(cls).items()):
            if type(value) is property and value.fset is None:
                setattr(cls, name, _property_replacement(registry, cls, name, value))

    return classmethod(__init_subclass__)


def _is_bound_function(value):
    """pybind11 functions are builtins whose ``__self__`` is the capsule of their record."""
    return isinstance(value, types.BuiltinFunctionType) and type(value.__self__).__name__ == "PyCapsule"


def _is_bound_method(value):
    """pybind11 puts methods into the class as ``instancemethod`` objects around the builtin."""
    return type(value).__name__ == "instancemethod" and _is_bound_function(getattr(value, "__func__", None))


def _wrap_function(function, target):
    prefix = f"{function.__name__}(): incompatible "

    @functools.wraps(function)
    def call(*args, **kwargs):
        # A boolean is a number to pybind11; the signature says whether one is meant (a type
        # test per argument, and the signatures read only when a boolean is given).
        if any(type(a) is bool for a in args) or any(type(v) is bool for v in kwargs.values()):
            message = target.boolean_for_number(args, kwargs)
            if message is not None:
                raise ArgumentError(message)
        try:
            return function(*args, **kwargs)
        except TypeError as error:
            if isinstance(error, ArgumentError) or not str(error).startswith(prefix):
                raise
            raise ArgumentError(target.explain(args, kwargs)) from error

    return call


def _no_constructor(registry, slot):
    """``__init__`` for a class without a constructor: says where such objects come from."""

    def __init__(self, *args, **kwargs):
        try:
            slot(self, *args, **kwargs)
        except TypeError as error:
            if "No constructor defined" not in str(error):
                raise
            raise ArgumentError(registry.no_constructor_message(type(self))) from error

    return __init__


def _property_replacement(registry, cls, name, value):
    """A property with the same getter and docstring whose setter explains itself, or None."""
    if value.fset is None:
        if value.fget is None:
            return None

        def read_only(instance, new_value):
            raise AttributeError(registry.read_only_message(type(instance), name))

        return property(value.fget, read_only, value.fdel, value.__doc__)
    if _is_bound_function(value.fset):
        target = _Target(registry, f"{cls.__name__}.{name}", value.fset, kind="setter", owner=cls)
        return property(value.fget, _wrap_function(value.fset, target), value.fdel, value.__doc__)
    return None


class _Registry:
    """The modules and classes of the core, and what the messages need to know about them."""

    def __init__(self, module):
        self.root = module
        self.modules = []
        self.classes = []
        self._walk_module(module)
        self._signature_cache = {}

    def _walk_module(self, module):
        self.modules.append(module)
        for value in list(vars(module).values()):
            if isinstance(value, types.ModuleType) and value.__name__.startswith(module.__name__ + "."):
                if value not in self.modules:
                    self._walk_module(value)
            elif self._is_own_class(value):
                self._walk_class(value)

    def _walk_class(self, cls):
        if cls in self.classes:
            return
        self.classes.append(cls)
        for value in list(vars(cls).values()):
            if self._is_own_class(value):
                self._walk_class(value)

    def _is_own_class(self, value):
        return (isinstance(value, type) and type(value).__name__ == "pybind11_type"
                and value.__module__.startswith(self.root.__name__))

    # Names as a script writes them.

    def public_module(self, dotted):
        """``cortexflow._core.shapes`` -> ``cortexflow.shapes`` (where scripts find the names)."""
        root = self.root.__name__
        package = root.rpartition(".")[0] or root
        if dotted == root or dotted.startswith(root + "."):
            return package + dotted[len(root):]
        return dotted

    def code_module(self, dotted):
        """The spelling of a module in a script (``import cortexflow as cf``): ``cf.shapes``."""
        module = self.public_module(dotted)
        package = self.root.__name__.rpartition(".")[0] or self.root.__name__
        if module == package or module.startswith(package + "."):
            return "cf" + module[len(package):]
        return module

    def code_name(self, cls):
        """The spelling of a class in a script: ``cf.shapes.Wall``, or ``cf._core.Hdf5Mode`` for
        one that the package does not export (looked up when a message needs it, after import)."""
        public = sys.modules.get(self.public_module(cls.__module__))
        value = public
        for part in cls.__qualname__.split("."):
            value = getattr(value, part, None)
        if public is None or not (isinstance(value, type) and issubclass(value, cls)):
            module = self.code_module(self.root.__name__) + "." + self.root.__name__.rpartition(".")[2]
            inner = cls.__module__[len(self.root.__name__):]
            return f"{module}{inner}.{cls.__qualname__}"
        return f"{self.code_module(cls.__module__)}.{cls.__qualname__}"

    def resolve(self, dotted):
        """The class a signature names (``cortexflow._core.shapes.Shape``), or None."""
        if "::" in dotted:
            # A C++ name: pybind11 writes those for classes bound after the function.
            matches = [cls for cls in self.classes if cls.__name__ == dotted.rpartition("::")[2]]
            return matches[0] if len(matches) == 1 else None
        root = self.root.__name__
        if not dotted.startswith(root + "."):
            return None
        value = self.root
        for part in dotted[len(root) + 1:].split("."):
            value = getattr(value, part, None)
            if value is None:
                return None
        return value if isinstance(value, type) else None

    # Signatures, parsed once when an explanation first needs them.

    def signatures(self, function):
        key = id(function)  # the cache holds the function too, so that its id stays its own
        if key not in self._signature_cache:
            self._signature_cache[key] = (function, _parse_docstring(function.__name__, function.__doc__ or ""))
        return self._signature_cache[key][1]

    def constructor_signatures(self, cls):
        init = vars(cls).get("__init__")
        function = getattr(init, "__wrapped__", None) or getattr(init, "__func__", None)
        if function is None or not _is_bound_function(function):
            return []
        return self.signatures(function)

    def keywords_of_constructor(self, cls):
        names = []
        for signature in self.constructor_signatures(cls):
            names.extend(p.name for p in signature.parameters if p.by_keyword and p.name not in names)
        return names

    def examples(self, cls):
        """Calls that make an object of ``cls``: its constructor, module functions that return it
        (the interaction factories), then its subclasses."""
        found = []
        own = self.constructor_signatures(cls)
        if own:
            found.append(self.example_call(self.code_name(cls), own[0]))
        for module in self.modules:
            for name, value in vars(module).items():
                function = getattr(value, "__wrapped__", value)
                if not _is_bound_function(function):
                    continue
                for signature in self.signatures(function):
                    returned = self.resolve(signature.returns)
                    if returned is not None and issubclass(returned, cls):
                        found.append(self.example_call(f"{self.code_module(module.__name__)}.{name}", signature))
                        break
        for subclass in type.__subclasses__(cls):
            if subclass in self.classes:
                found.extend(example for example in self.examples(subclass) if example not in found)
        return found

    @staticmethod
    def example_call(name, signature):
        """``name(a=..., b=...)`` with the required arguments (``...`` for those pybind11 has no
        name for)."""
        required = [p for p in signature.parameters if p.name != "self" and p.kind not in ("*", "**")
                    and not p.has_default]
        return f"{name}({', '.join('...' if p.kind == 'positional-only' else f'{p.name}=...' for p in required)})"

    def describe_class(self, cls, plural=False):
        members = getattr(cls, "__members__", None)
        if isinstance(members, Mapping):
            options = ", ".join(f"{self.code_name(cls)}.{member}" for member in members)
            return f"{self.code_name(cls)} values ({options})" if plural else f"one of {options}"
        examples = self.examples(cls)
        own = bool(self.constructor_signatures(cls))
        if examples and not own:
            kind = f"{self.public_module(cls.__module__)} {cls.__name__.lower()}"
            noun = kind + "s" if plural else ("an " if kind[0] in "aeiou" else "a ") + kind
            return f"{noun} such as {examples[0]}"
        if examples:
            return f"{self.code_name(cls)} objects, e.g. {examples[0]}" if plural else \
                f"a {self.code_name(cls)}, e.g. {examples[0]}"
        hint = _NO_CONSTRUCTOR_HINTS.get(cls.__name__)
        noun = f"{self.code_name(cls)} objects" if plural else f"a {self.code_name(cls)}"
        return f"{noun} ({hint})" if hint else noun

    def no_constructor_message(self, cls):
        hint = _NO_CONSTRUCTOR_HINTS.get(cls.__name__)
        if hint is None:
            examples = [e for e in self.examples(cls)][:4]
            hint = ("create one of its kinds instead, e.g. " + ", ".join(examples)) if examples else \
                "such objects are returned by other calls of the engine"
        return f"{cls.__name__}: cannot be created directly (it has no constructor); {hint}"

    def read_only_message(self, owner, name):
        """``owner``: the class of the object assigned to (an inherited property is named
        after it, and the hints of its bases apply)."""
        label = f"{owner.__name__}.{name}"
        hint = next((_READ_ONLY_HINTS[(cls.__name__, name)] for cls in owner.__mro__
                     if (cls.__name__, name) in _READ_ONLY_HINTS), None)
        if hint is None:
            core_class = next((cls for cls in owner.__mro__ if cls in self.classes), owner)
            if name in self.keywords_of_constructor(core_class):
                hint = (f"it is fixed at construction; create a new {owner.__name__}({name}=...) instead"
                        + _AFTER_CONSTRUCTION.get(owner.__name__, ""))
            else:
                hint = "the engine computes it; it cannot be assigned"
        return f"{label} is read-only: {hint}"


class _Target:
    """One wrapped callable: how to name it in a message and where its signatures are."""

    def __init__(self, registry, label, function, kind, owner=None):
        self.registry = registry
        self.label = label
        self.function = function
        self.kind = kind
        self.owner = owner

    def explain(self, args, kwargs):
        """The message for a refused call; named after the class of the object it was called
        on, so that an inherited method reads ``Sphere.signed_distance``."""
        if self.kind != "function" and args and self.owner is not None and isinstance(args[0], self.owner):
            member = self.label.partition(".")[2]
            label = type(args[0]).__name__ + (f".{member}" if member else "")
            if label != self.label:
                return _Target(self.registry, label, self.function, self.kind, self.owner).explain(args, kwargs)
        try:
            return self._explain(args, kwargs)
        except Exception as failure:  # an explanation must never hide the user's mistake
            return f"{self.label}: the arguments are not allowed ({type(failure).__name__} while explaining)"

    def _explain(self, args, kwargs):
        signatures = self.registry.signatures(self.function)
        if not signatures:
            return f"{self.label}: the arguments {_given(args, kwargs, self.kind)} are not allowed"
        bindings = [_bind(signature, args, kwargs) for signature in signatures]
        structural = [binding for binding in bindings if not binding.problems]
        if not structural:
            best = min(bindings, key=lambda binding: len(binding.problems))
            message = self._structural_message(best)
            if all(problem == "missing" for problem, _ in best.problems):
                # A value of the wrong type is the likelier mistake; name it first.
                failure = self._first_type_failure(best)
                if failure:
                    name, value, allowed = failure
                    missing = ", ".join(detail for _, detail in best.problems)
                    return (f"{self._value_label(name)} = {_short_repr(value)} is not allowed; allowed: {allowed} "
                            f"(also missing: {missing})")
            return message
        failures = [self._first_type_failure(binding) for binding in structural]
        if all(failures):
            names = {failure[0] for failure in failures}
            if len(names) == 1:
                name, value = failures[0][0], failures[0][1]
                allowed = []
                for failure in failures:
                    if failure[2] not in allowed:
                        allowed.append(failure[2])
                return f"{self._value_label(name)} = {_short_repr(value)} is not allowed; allowed: " + \
                    _join_alternatives(allowed)
            name, value, allowed = failures[0]
            return f"{self._value_label(name)} = {_short_repr(value)} is not allowed; allowed: {allowed}"
        for binding in structural:
            failure = self._first_range_failure(binding)
            if failure:
                name, value, allowed = failure
                return f"{self._value_label(name)} = {_short_repr(value)} is not allowed; allowed: {allowed}"
        forms = "; ".join(signature.text for signature in signatures)
        return f"{self.label}: the arguments {_given(args, kwargs, self.kind)} are not allowed; allowed: {forms}"

    def _value_label(self, name):
        if self.kind == "setter":
            return self.label
        if name.startswith("arg") and name[3:].isdigit():  # no py::arg: pybind11 numbers the arguments
            return f"{self.label}: argument {int(name[3:]) + 1}"
        return f"{self.label}: {name}"

    def _structural_message(self, binding):
        signature = binding.signature
        keywords = [p.name for p in signature.parameters if p.by_keyword]
        problem, detail = binding.problems[0]
        if problem == "keyword":
            suggestion = difflib.get_close_matches(detail, keywords, n=1, cutoff=0.5)
            if not suggestion:
                suggestion = [k for k in keywords if detail in k or k in detail][:1]
            allowed = f"(allowed: {', '.join(keywords)})" if keywords else "(it takes no keyword arguments)"
            hint = f"; did you mean {suggestion[0]!r}? " if suggestion else " "
            return f"{self.label}: unknown keyword {detail!r}{hint}{allowed}"
        if problem == "positional-only":
            return f"{self.label}: argument {detail!r} can only be given by position, not as a keyword"
        if problem == "positional":
            given, most = detail
            offset = 1 if signature.parameters and signature.parameters[0].name == "self" else 0
            given -= offset
            most -= offset
            if most == 0 and keywords:
                return (f"{self.label}: takes keyword arguments only ({given} positional given); allowed keywords: "
                        f"{', '.join(keywords)}, e.g. {self._call_example(signature)}")
            names = [p.name for p in signature.parameters if p.by_position and p.name != "self"]
            if most == 0:
                return f"{self.label}: takes no arguments ({given} given)"
            return (f"{self.label}: takes at most {most} positional argument{'s' if most != 1 else ''} "
                    f"({given} given): {', '.join(names) or 'none'}")
        if problem == "twice":
            return f"{self.label}: argument {detail!r} is given twice (by position and by keyword)"
        required = [p.name for p in signature.parameters
                    if not p.has_default and p.kind not in ("*", "**") and p.name != "self"]
        return (f"{self.label}: missing required argument {detail!r} (required: {', '.join(required)}; "
                f"e.g. {self._call_example(signature)})")

    def _call_example(self, signature):
        return _Registry.example_call(self.label, signature)

    def boolean_for_number(self, args, kwargs):
        """The message for a boolean given where the signature wants a number (pybind11 would
        take True for 1.0), or None: one check for every bound callable, not one per class."""
        for signature in self.registry.signatures(self.function):
            binding = _bind(signature, args, kwargs)
            if binding.problems:
                continue
            for parameter, value in binding.values:
                if isinstance(value, (bool, np.bool_)) and _parse_annotation(parameter.annotation).base in (
                        _FLOATS | _INTEGERS):
                    return (f"{self._value_label(parameter.name)} = {value!r} is not allowed; allowed: a number "
                            "(not a boolean)")
            return None
        return None

    def _first_type_failure(self, binding):
        for parameter, value in binding.values:
            if parameter.name == "self" and parameter is binding.signature.parameters[0]:
                continue
            annotation = _parse_annotation(parameter.annotation)
            if _accepts(self.registry, annotation, value) is False:
                return parameter.name, value, _describe(self.registry, annotation)
        return None

    def _first_range_failure(self, binding):
        for parameter, value in binding.values:
            annotation = _parse_annotation(parameter.annotation)
            if not _mentions_int(annotation) or isinstance(value, bool) or not hasattr(type(value), "__index__"):
                continue
            number = value.__index__()
            if number < 0:
                return parameter.name, value, "an integer >= 0"
            if number >= 2**31:
                return parameter.name, value, "a smaller integer (one that fits the engine's C++ integer type)"
        return None


# Signatures as pybind11 writes them: "name(self: cls, a: float, *, b: str = 'x') -> ret".


class _Parameter:
    def __init__(self, name, annotation, has_default, kind):
        self.name = name
        self.annotation = annotation
        self.has_default = has_default
        self.kind = kind  # "positional-only", "either", "keyword-only", "*" or "**"

    @property
    def by_keyword(self):
        return self.kind in ("either", "keyword-only") and self.name != "self"

    @property
    def by_position(self):
        return self.kind in ("positional-only", "either")


class _Signature:
    def __init__(self, text, parameters, returns):
        self.text = text
        self.parameters = parameters
        self.returns = returns


def _parse_docstring(name, doc):
    lines = doc.splitlines()
    overloaded = any(line.strip() == "Overloaded function." for line in lines[:3])
    signatures = []
    for line in lines:
        text = line.strip()
        if overloaded:
            number, dot, rest = text.partition(". ")
            if not (dot and number.isdigit()):
                continue
            text = rest
        if not text.startswith(name + "("):
            continue
        parsed = _parse_signature(text, name)
        if parsed is not None:
            signatures.append(parsed)
        if not overloaded:
            break
    return signatures


def _parse_signature(text, name):
    start = len(name)
    end = _matching_parenthesis(text, start)
    if end is None:
        return None
    parameters = []
    kind = "either"
    for part in _split_top_level(text[start + 1:end], ","):
        part = part.strip()
        if not part:
            continue
        if part == "/":
            for parameter in parameters:
                parameter.kind = "positional-only"
            continue
        if part == "*":
            kind = "keyword-only"
            continue
        declaration, has_default = part, False
        pieces = _split_top_level(part, "=")
        if len(pieces) > 1:
            declaration, has_default = pieces[0], True
        parameter_name, _, annotation = declaration.partition(":")
        parameter_name, annotation = parameter_name.strip(), annotation.strip()
        if parameter_name.startswith("**"):
            parameters.append(_Parameter(parameter_name[2:], annotation, True, "**"))
        elif parameter_name.startswith("*"):
            parameters.append(_Parameter(parameter_name[1:], annotation, True, "*"))
            kind = "keyword-only"
        else:
            unnamed = parameter_name.startswith("arg") and parameter_name[3:].isdigit()
            parameters.append(_Parameter(parameter_name, annotation, has_default,
                                         "positional-only" if unnamed else kind))
    returns = text[end + 1:].strip()
    returns = returns[2:].strip() if returns.startswith("->") else ""
    return _Signature(text, parameters, returns)


def _matching_parenthesis(text, start):
    depth = 0
    quote = None
    for index in range(start, len(text)):
        character = text[index]
        if quote:
            if character == quote:
                quote = None
        elif character in "'\"":
            quote = character
        elif character in "([{<":
            depth += 1
        elif character in ")]}>" and not (character == ">" and text[index - 1] == "-"):
            depth -= 1
            if depth == 0:
                return index if character == ")" else None
    return None


def _split_top_level(text, separator):
    parts, depth, quote, current = [], 0, None, []
    for index, character in enumerate(text):
        if quote:
            if character == quote:
                quote = None
        elif character in "'\"":
            quote = character
        elif character in "([{<":
            depth += 1
        elif character in ")]}>" and not (character == ">" and text[index - 1] == "-"):
            depth -= 1
        elif character == separator and depth == 0:
            if separator == "=" and (text[index - 1:index] in "<>!=" or text[index + 1:index + 2] == "="):
                current.append(character)
                continue
            parts.append("".join(current))
            current = []
            continue
        current.append(character)
    parts.append("".join(current))
    return parts


class _Binding:
    """Which parameter each given argument lands on, and what does not fit."""

    def __init__(self, signature):
        self.signature = signature
        self.values = []
        self.problems = []


def _bind(signature, args, kwargs):
    binding = _Binding(signature)
    parameters = signature.parameters
    positional = [p for p in parameters if p.by_position]
    takes_args = any(p.kind == "*" for p in parameters)
    takes_kwargs = any(p.kind == "**" for p in parameters)
    filled = set()
    for index, value in enumerate(args):
        if index < len(positional):
            binding.values.append((positional[index], value))
            filled.add(positional[index].name)
        elif not takes_args:
            binding.problems.append(("positional", (len(args), len(positional))))
            break
    by_name = {p.name: p for p in parameters if p.kind not in ("*", "**")}
    for name, value in kwargs.items():
        parameter = by_name.get(name)
        if parameter is None or parameter.name == "self":
            if not takes_kwargs:
                binding.problems.append(("keyword", name))
        elif parameter.kind == "positional-only":
            binding.problems.append(("positional-only", name))
        elif name in filled:
            binding.problems.append(("twice", name))
        else:
            binding.values.append((parameter, value))
            filled.add(name)
    for parameter in parameters:
        if parameter.kind not in ("*", "**") and not parameter.has_default and parameter.name not in filled:
            binding.problems.append(("missing", parameter.name))
    order = {"keyword": 0, "positional-only": 1, "positional": 2, "twice": 3, "missing": 4}
    binding.problems.sort(key=lambda problem: order[problem[0]])
    return binding


# Annotations: "Optional[float]", "List[float[3]]", "numpy.ndarray[numpy.float64]", class paths.


class _Type:
    def __init__(self, name, arguments=()):
        self.name = name
        self.arguments = list(arguments)

    @property
    def base(self):
        for prefix in ("typing.", "collections.abc.", "numpy.typing."):
            if self.name.startswith(prefix):
                return self.name[len(prefix):]
        return self.name


def _parse_annotation(text):
    tokens = _tokens(text)
    position = [0]

    def peek():
        return tokens[position[0]] if position[0] < len(tokens) else None

    def take():
        token = peek()
        position[0] += 1
        return token

    def union():
        options = [single()]
        while peek() == "|":
            take()
            options.append(single())
        return options[0] if len(options) == 1 else _Type("Union", options)

    def single():
        token = take()
        if token == "[":
            items = sequence("]")
            return _Type("[]", items)
        node = _Type(token or "")
        if peek() == "[":
            take()
            node.arguments = sequence("]")
        elif peek() == "(":
            take()
            node.arguments = sequence(")")
        return node

    def sequence(closing):
        items = []
        while peek() not in (closing, None):
            items.append(union())
            if peek() == ",":
                take()
        take()
        return items

    try:
        return union()
    except (IndexError, RecursionError):
        return _Type(text)


def _tokens(text):
    tokens, current = [], []
    for character in text:
        if character in "[](),|":
            if current:
                tokens.append("".join(current).strip())
                current = []
            tokens.append(character)
        elif character.isspace():
            if current:
                tokens.append("".join(current))
                current = []
        else:
            current.append(character)
    if current:
        tokens.append("".join(current))
    return [token for token in tokens if token]


def _fixed_size(node):
    """(element type, n) for pybind11's std::array spelling "List[float[3]]" (and the newer
    "Annotated[list[float], FixedSize(3)]"), else None."""
    if node.base in ("List", "list") and len(node.arguments) == 1:
        element = node.arguments[0]
        if len(element.arguments) == 1 and element.arguments[0].name.isdigit():
            return _Type(element.name), int(element.arguments[0].name)
    if node.base == "Annotated" and len(node.arguments) >= 2:
        for extra in node.arguments[1:]:
            if extra.base == "FixedSize" and extra.arguments and extra.arguments[0].name.isdigit():
                inner = node.arguments[0]
                element = inner.arguments[0] if inner.arguments else _Type("object")
                return element, int(extra.arguments[0].name)
    return None


def _union_options(node):
    if node.base == "Union":
        return node.arguments
    if node.base == "Optional" and node.arguments:
        return [node.arguments[0], _Type("None")]
    return None


_FLOATS = {"float", "SupportsFloat"}
_INTEGERS = {"int", "SupportsInt", "SupportsIndex"}


def _accepts(registry, node, value):
    """Whether pybind11 would convert ``value`` to ``node``: True, False, or None when this
    module does not know the type (then it blames nothing)."""
    options = _union_options(node)
    if options is not None:
        results = [_accepts(registry, option, value) for option in options]
        if True in results:
            return True
        return None if None in results else False
    fixed = _fixed_size(node)
    if fixed is not None:
        element, size = fixed
        return _accepts_sequence(registry, value, [element] * size)
    base = node.base
    if base in ("None", "NoneType"):
        return value is None
    if base in ("object", "Any", "handle"):
        return True
    if base in _FLOATS:
        return not isinstance(value, (str, bytes)) and (hasattr(type(value), "__float__")
                                                        or hasattr(type(value), "__index__"))
    if base in _INTEGERS:
        return not isinstance(value, (float, str, bytes)) and (hasattr(type(value), "__index__")
                                                               or hasattr(type(value), "__int__"))
    if base == "complex":
        return not isinstance(value, (str, bytes)) and any(
            hasattr(type(value), slot) for slot in ("__complex__", "__float__", "__index__"))
    if base == "bool":
        return value is None or isinstance(value, (bool, np.bool_)) or hasattr(type(value), "__bool__")
    if base in ("str", "bytes"):
        return isinstance(value, (str, bytes, bytearray))
    if base == "PathLike" or node.name == "os.PathLike":
        return isinstance(value, (str, bytes, os.PathLike))
    if base in ("List", "list", "Sequence", "Iterable", "Set", "set"):
        if not _is_sequence(value):
            return False
        if node.arguments:
            results = [_accepts(registry, node.arguments[0], item) for item in value]
            return False if False in results else True
        return True
    if base in ("Tuple", "tuple"):
        if node.arguments and node.arguments[-1].name != "...":
            return _accepts_sequence(registry, value, node.arguments)
        return _is_sequence(value)
    if base in ("Dict", "dict", "Mapping"):
        return isinstance(value, Mapping)
    if base == "Callable":
        return callable(value)
    if node.name.startswith("numpy.ndarray") or base in ("NDArray", "ArrayLike"):
        return _accepts_array(node, value)
    cls = registry.resolve(node.name)
    if cls is not None:
        return value is None or isinstance(value, cls)
    return None


def _is_sequence(value):
    """pybind11's list caster takes any sequence but a string."""
    return not isinstance(value, (str, bytes, bytearray, Mapping)) and hasattr(type(value), "__getitem__") \
        and hasattr(type(value), "__len__")


def _accepts_sequence(registry, value, elements):
    if not _is_sequence(value) or len(value) != len(elements):
        return False
    results = [_accepts(registry, element, item) for element, item in zip(elements, value)]
    return False if False in results else (None if None in results else True)


def _array_dtype(node):
    for argument in node.arguments:
        try:
            return np.dtype(argument.name.replace("numpy.", ""))
        except TypeError:
            continue
    return None


def _accepts_array(node, value):
    """``py::array_t<T>`` converts anything NumPy can (forcecast); a plain ``py::array`` takes
    only NumPy arrays."""
    dtype = _array_dtype(node)
    if dtype is None:
        return isinstance(value, np.ndarray)
    try:
        np.asarray(value, dtype=dtype)
    except (TypeError, ValueError, OverflowError):
        return False
    return True


def _mentions_int(node):
    options = _union_options(node)
    if options is not None:
        return any(_mentions_int(option) for option in options)
    return node.base in _INTEGERS


def _describe(registry, node, plural=False):
    """What a script may pass for ``node``, in words."""
    options = _union_options(node)
    if options is not None:
        return _join_alternatives([_describe(registry, option, plural) for option in options])
    fixed = _fixed_size(node)
    if fixed is not None:
        element, size = fixed
        words = _describe(registry, element, plural=True)
        example = _example_value(element, size)
        text = f"{size} {words}" + (f", e.g. {example}" if example else "")
        return f"sequences of {text}" if plural else text
    base = node.base
    singular_plural = {
        "None": ("None", "None"), "NoneType": ("None", "None"),
        "object": ("anything", "anything"), "Any": ("anything", "anything"),
        "bool": ("True or False", "booleans"), "str": ("a string", "strings"), "bytes": ("bytes", "bytes"),
        "complex": ("a (complex) number", "(complex) numbers"),
        "Dict": ("a dict", "dicts"), "dict": ("a dict", "dicts"), "Mapping": ("a dict", "dicts"),
        "Callable": ("a callable (a function)", "callables"),
        "PathLike": ("a path (str or pathlib.Path)", "paths"),
    }
    for names, words in ((_FLOATS, ("a number", "numbers")), (_INTEGERS, ("an integer", "integers"))):
        if base in names:
            return words[1] if plural else words[0]
    if base in singular_plural:
        return singular_plural[base][1 if plural else 0]
    if base in ("List", "list", "Sequence", "Iterable", "Set", "set"):
        inner = _describe(registry, node.arguments[0], plural=True) if node.arguments else "items"
        return f"lists of {inner}" if plural else f"a list of {inner}"
    if base in ("Tuple", "tuple"):
        parts = ", ".join(_describe(registry, argument) for argument in node.arguments)
        return f"tuples ({parts})" if plural else f"a tuple ({parts})"
    if node.name.startswith("numpy.ndarray") or base in ("NDArray", "ArrayLike"):
        dtype = _array_dtype(node)
        if dtype is None:
            return "NumPy arrays" if plural else "a NumPy array (e.g. numpy.asarray(...))"
        kinds = {"b": "booleans", "i": "integers", "u": "integers", "f": "numbers", "c": "complex numbers"}
        items = kinds.get(dtype.kind, dtype.name)
        return f"arrays of {items}" if plural else f"an array of {items} (anything numpy.asarray takes)"
    cls = registry.resolve(node.name)
    if cls is not None:
        return registry.describe_class(cls, plural)
    return node.name


def _example_value(element, size):
    if element.base in _FLOATS:
        return "(" + ", ".join(["1.0"] + ["0.0"] * (size - 1)) + ")"
    if element.base in _INTEGERS:
        return "(" + ", ".join(["1"] + ["0"] * (size - 1)) + ")"
    if element.base == "bool":
        return "(" + ", ".join(["True"] * size) + ")"
    return ""


def _join_alternatives(words):
    unique = []
    for word in words:
        if word not in unique:
            unique.append(word)
    if len(unique) <= 1:
        return "".join(unique)
    return ", ".join(unique[:-1]) + " or " + unique[-1]


_REPR = reprlib.Repr()
_REPR.maxstring = 60
_REPR.maxother = 60
_REPR.maxlist = 6
_REPR.maxtuple = 6


def _short_repr(value):
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape} and dtype {value.dtype}"
    return _REPR.repr(value)


def _given(args, kwargs, kind):
    shown = list(args[1:] if kind in ("constructor", "method", "setter") else args)
    parts = [_short_repr(value) for value in shown] + [f"{k}={_short_repr(v)}" for k, v in kwargs.items()]
    return "(" + ", ".join(parts) + ")"


def install_python(*owners):
    """Wraps the public functions of the Python modules and the public methods of the Python
    classes in ``owners`` so that a TypeError (a missing or unknown argument, a value of a type
    the code cannot use) becomes an ArgumentError naming the function, the arguments it takes
    and the original message: the project's promise of ValueError for bad input holds for the
    pure-Python API as for the core's. A call that succeeds costs one Python frame."""
    for owner in owners:
        is_class = isinstance(owner, type)
        for name, value in list(vars(owner).items()):
            if name.startswith("_") and name != "__init__":
                continue
            if is_class and type(value) is property and value.fset is not None \
                    and not getattr(value.fset, _GUARDED, False):
                setter = _guard_python(value.fset, f"{owner.__name__}.{name} =")
                setattr(owner, name, property(value.fget, setter, value.fdel, value.__doc__))
            elif is_class and isinstance(value, (staticmethod, classmethod)):
                function = value.__func__
                if isinstance(function, types.FunctionType) and not getattr(function, _GUARDED, False):
                    setattr(owner, name, type(value)(_guard_python(function, f"{owner.__name__}.{name}")))
            elif isinstance(value, types.FunctionType) and not getattr(value, _GUARDED, False):
                if not is_class and getattr(value, "__module__", None) != owner.__name__:
                    continue  # imported from elsewhere: guarded there, if at all
                label = (owner.__name__ if name == "__init__" else f"{owner.__name__}.{name}") if is_class else \
                    f"{owner.__name__.rpartition('.')[2]}.{name}"
                setattr(owner, name, _guard_python(value, label))


_GUARDED = "_cortexflow_guarded"


def _guard_python(function, label):
    import inspect

    signature = inspect.signature(function)

    @functools.wraps(function)
    def call(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except TypeError as error:
            if isinstance(error, ArgumentError) or _raised_by_user_code(error):
                raise
            raise ArgumentError(_explain_python(label, signature, args, kwargs, error)) from error

    setattr(call, _GUARDED, True)
    return call


_PACKAGE = os.path.dirname(os.path.abspath(__file__))


def _raised_by_user_code(error):
    """Whether a TypeError came from a user's callback (an observer, a stop condition, a
    profile function) called by the engine: that one is the user's, not a wrong argument."""
    frame = error.__traceback__
    while frame.tb_next is not None:
        frame = frame.tb_next
    filename = os.path.abspath(frame.tb_frame.f_code.co_filename)
    ours = filename.startswith(_PACKAGE) or f"{os.sep}numpy{os.sep}" in filename or filename.startswith("<")
    return not ours


def _explain_python(label, signature, args, kwargs, error):
    parameters = [p for p in signature.parameters.values() if p.name != "self"]
    names = [p.name for p in parameters if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    accepts_any = any(p.kind == p.VAR_KEYWORD for p in parameters)
    unknown = [k for k in kwargs if k not in names and not accepts_any]
    if label.endswith(" ="):
        given = args[1] if len(args) > 1 else None
        return f"{label} {_short_repr(given)} is not allowed ({error})"
    if unknown:
        key = unknown[0]
        match = difflib.get_close_matches(key, names, n=1)
        hint = f"; did you mean {match[0]!r}?" if match else ""
        return f"{label}: unknown keyword {key!r}{hint} (allowed: {', '.join(names) or 'none'})"
    try:
        signature.bind(*args, **kwargs)
    except TypeError as binding:
        return f"{label}: {binding}; allowed: {label.rpartition('.')[2]}({', '.join(names)})"
    return f"{label}: an argument has a type it cannot take ({error}); allowed: {label.rpartition('.')[2]}({', '.join(names)})"
