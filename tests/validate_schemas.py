#!/usr/bin/env python3
"""Validates syntune JSON files against experiments/schema/ with python3-jsonschema.

    validate_schemas.py SCHEMA_DIR FILE...

The schema of each FILE is chosen by its version key, as `syntune validate` does:
syntune_tuning, syntune_gains or syntune_compare, else the experiment schema. The four
schemas are first checked against the JSON Schema 2020-12 meta-schema. For each file
this prints "FILE: valid <format> file", or one line "FILE: json.path: message" per
problem. Exit status: 0 every file valid, 1 some file invalid, 2 bad usage, an
unreadable file or an invalid schema, 3 jsonschema is not installed.

It is an independent check of the loader (tests/test_schemas.cpp): it shares no code
with syntune. It works with jsonschema 4.10 (Debian 12's python3-jsonschema) and later
(the `referencing` registry, 4.18+).
"""
import json
import os
import sys

try:
    import jsonschema
    from jsonschema import Draft202012Validator
except ImportError:
    print("validate_schemas.py: python3-jsonschema (4.x) is not installed", file=sys.stderr)
    sys.exit(3)

SCHEMAS = {
    "experiment": "experiment.schema.json",
    "tuning": "tuning.schema.json",
    "gains": "gains.schema.json",
    "comparison": "compare.schema.json",
    "reproduction": "reproduce.schema.json",
}
VERSION_KEYS = [("syntune_tuning", "tuning"), ("syntune_gains", "gains"),
                ("syntune_compare", "comparison"), ("syntune_reproduce", "reproduction")]


def load_schemas(folder):
    schemas = {}
    for fmt, name in SCHEMAS.items():
        with open(os.path.join(folder, name), encoding="utf-8") as f:
            schema = json.load(f)
        Draft202012Validator.check_schema(schema)
        schemas[fmt] = schema
    return schemas


def make_validators(schemas):
    """One validator per format, each resolving $ref to the other schemas by $id."""
    try:
        from referencing import Registry, Resource  # jsonschema >= 4.18
        registry = Registry().with_resources(
            (s["$id"], Resource.from_contents(s)) for s in schemas.values())
        return {fmt: Draft202012Validator(s, registry=registry) for fmt, s in schemas.items()}
    except ImportError:
        store = {s["$id"]: s for s in schemas.values()}
        return {
            fmt: Draft202012Validator(
                s, resolver=jsonschema.RefResolver(base_uri=s["$id"], referrer=s, store=store))
            for fmt, s in schemas.items()
        }


def format_of(document):
    if isinstance(document, dict):
        for key, fmt in VERSION_KEYS:
            if key in document:
                return fmt
    return "experiment"


def json_path(parts):
    """controller.mu.inputs.e.sets[1].sigma, as the loader names keys."""
    text = ""
    for p in parts:
        if isinstance(p, int):
            text += "[%d]" % p
        else:
            text += ("." if text else "") + str(p)
    return text or "(document)"


def message_of(error):
    """The validator's message, with a long value (the repr of a whole section) cut out."""
    text = repr(error.instance)
    if len(text) > 60 and text in error.message:
        return error.message.replace(text, "the value", 1)
    return error.message


def leaf_errors(error):
    """The most specific errors under an anyOf / oneOf failure, else the error itself."""
    if not error.context:
        return [error]
    out = []
    for sub in error.context:
        out.extend(leaf_errors(sub))
    return out


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    try:
        validators = make_validators(load_schemas(argv[1]))
    except (OSError, ValueError, jsonschema.SchemaError) as e:
        print("validate_schemas.py: bad schema folder %s: %s" % (argv[1], e), file=sys.stderr)
        return 2
    status = 0
    for path in argv[2:]:
        try:
            with open(path, encoding="utf-8") as f:
                document = json.load(f)
        except (OSError, ValueError) as e:
            print("%s: (document): %s" % (path, e))
            return 2
        fmt = format_of(document)
        errors = sorted(validators[fmt].iter_errors(document), key=lambda e: list(e.absolute_path))
        if not errors:
            print("%s: valid %s file" % (path, fmt))
            continue
        status = 1
        for error in errors:
            # the top error first, then what each alternative of an anyOf asked for
            print("%s: %s: %s" % (path, json_path(error.absolute_path), message_of(error)))
            if error.context:
                for leaf in leaf_errors(error):
                    print("%s: %s:   (alternative) %s" %
                          (path, json_path(leaf.absolute_path), message_of(leaf)))
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
