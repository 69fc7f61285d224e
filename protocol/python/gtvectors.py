"""The line format of the shared test-vector files (protocol/vectors/*.hex),
read by test_gtwire.py and test_gthostlink.py alike:

    RECORD NAME key=value key=value ...     # '#' starts a comment line

Values are decimal integers, comma lists of them, hex byte strings
(pairs, optionally with '_' between bytes), or an error name; what each
key holds is the reading test's business."""
import re

INT = re.compile(r"-?[0-9]+\Z")
_HEXBYTES = re.compile(r"(?:[0-9A-Fa-f]{2})+\Z")


def parse_hex(text: str) -> bytes:
    """Hex pairs, optionally with '_' between bytes; '' is no bytes."""
    if text == "":
        return b""
    parts = text.split("_")
    if not all(_HEXBYTES.match(p) for p in parts):
        raise ValueError(f"bad hex {text!r}")
    return bytes.fromhex("".join(parts))


def split_line(where: str, line: str, records) -> tuple[str, str, dict[str, str]] | None:
    """(record, name, {key: value}) of one line, None for a blank or comment
    line; ValueError naming 'where' for an unknown record, a missing name,
    a token that is not key=value, or a key given twice."""
    tokens = line.split()
    if not tokens or tokens[0].startswith("#"):
        return None
    if tokens[0] not in records:
        raise ValueError(f"{where}: unknown record {tokens[0]!r}")
    if len(tokens) < 2 or "=" in tokens[1]:
        raise ValueError(f"{where}: missing vector name")
    values: dict[str, str] = {}
    for tok in tokens[2:]:
        key, eq, value = tok.partition("=")
        if not eq or not key:
            raise ValueError(f"{where}: bad token {tok!r}")
        if key in values:
            raise ValueError(f"{where}: {key} given twice")
        values[key] = value
    return tokens[0], tokens[1], values


def split_values(where: str, values: dict[str, str], hex_keys,
                 errors=("EINVAL", "ESHORT")) -> tuple[dict[str, list[int]], dict[str, bytes],
                                                      str | None]:
    """(integer lists, byte strings, err) of a line's values: the keys in
    hex_keys hold hex bytes, err= one of errors, any other key a comma list
    of decimal integers; ValueError naming 'where' for anything else."""
    ints: dict[str, list[int]] = {}
    blobs: dict[str, bytes] = {}
    err = None
    for key, value in values.items():
        if key in hex_keys:
            blobs[key] = parse_hex(value)
        elif key == "err":
            if value not in errors:
                raise ValueError(f"{where}: unknown error {value!r}")
            err = value
        elif all(INT.match(x) for x in value.split(",")):
            ints[key] = [int(x) for x in value.split(",")]
        else:
            raise ValueError(f"{where}: bad value {key}={value}")
    return ints, blobs, err


def read_vectors(path, parse_line) -> list:
    """parse_line(lineno, line) of each line of the file at path, without
    the Nones it gives for blank and comment lines."""
    out = []
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        v = parse_line(lineno, line)
        if v is not None:
            out.append(v)
    return out


class DocListing:
    """The vector files listed verbatim in a document (docs/protocol.md)
    between two marker comments, so the document cannot drift from the
    files: `current()` is what the tests assert, `write()` what the test
    file's --write-doc runs. The markers name that command."""

    def __init__(self, doc, tag: str, files, write_cmd: str):
        self.doc = doc
        self.files = list(files)
        self.write_cmd = write_cmd
        self.begin = f"<!-- BEGIN GENERATED {tag}: {write_cmd} -->"
        self.end = f"<!-- END GENERATED {tag} -->"

    def render(self) -> str:
        parts = [self.begin, ""]
        for path in self.files:
            text = path.read_text().rstrip("\n")
            parts += [f"### protocol/vectors/{path.name}", "", "```text", text, "```", ""]
        parts.append(self.end)
        return "\n".join(parts)

    def _span(self, text: str) -> tuple[int, int]:
        begin = text.index(self.begin)
        return begin, text.index(self.end, begin) + len(self.end)

    def current(self) -> bool:
        text = self.doc.read_text()
        begin, end = self._span(text)
        return text[begin:end] == self.render()

    def write(self) -> None:
        text = self.doc.read_text()
        begin, end = self._span(text)
        self.doc.write_text(text[:begin] + self.render() + text[end:])

    def main(self, test_file: str) -> None:
        """A test file run as a script: --write-doc refreshes the listing,
        no arguments run the file's tests under pytest."""
        import sys

        import pytest

        if sys.argv[1:] == ["--write-doc"]:
            self.write()
        else:
            sys.exit(pytest.main([test_file, "-q"]))
