"""Argument checks of the ``sc-drake`` command line, run before any work (pure: no pydrake).

Each ``parse_*`` function is an argparse ``type=``: it takes the text of one argument and
returns the value or raises :class:`argparse.ArgumentTypeError` with a message of the form
``expected ..., got 'TEXT'``. The parser of :mod:`sc_drake.cli` prints it as one line
``sc-drake <cmd>: --arg: expected ..., got 'TEXT'`` and exits with code 2.

Ranges (stated once, here):

- counts (cycles, operators): integers in [1, :data:`MAX_COUNT`];
- workers: integers in [1, :data:`MAX_WORKERS`];
- seeds: integers in [0, :data:`MAX_SEED`];
- durations, rates, timeouts: finite numbers > 0;
- Meshcat ports: 0 (any free port) or [1024, 65535] (Drake's precondition);
- input files: exist, are regular files, readable and not empty;
- output folders and files: creatable (no part of the path is a file, names fit, and a
  temporary entry can be made, and is removed at once, in the nearest existing folder);
- a Dask scheduler address: ``[tcp://|tls://]HOST:PORT`` that accepts a TCP connection within
  :data:`SCHEDULER_TIMEOUT_S` seconds (name resolution included).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import socket
import tempfile
import threading
from pathlib import Path

MAX_COUNT = 1_000_000
MAX_WORKERS = 256
MAX_SEED = 2**63 - 1
SCHEDULER_TIMEOUT_S = 5.0
PORT_RANGE = (1024, 65535)


class CheckError(ValueError):
    """An argument that fails its check; the message is one line without the argument name."""


def _fail(message: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(" ".join(message.split()))


def _int(text: str, what: str) -> int:
    s = text.strip()
    # int() also takes "1_000" and non-ASCII digits; accept plain ASCII integers only
    body = s[1:] if s[:1] in "+-" else s
    if not body or not body.isascii() or not body.isdigit():
        raise _fail(f"expected {what}, got {text!r}")
    return int(s)


def int_in(low: int, high: int, what: str | None = None):
    """A ``type=`` for integers in [low, high]."""
    desc = what or f"an integer in [{low}, {high}]"

    def parse(text: str) -> int:
        value = _int(text, desc)
        if not low <= value <= high:
            raise _fail(f"expected {desc}, got {text!r}")
        return value

    parse.__name__ = "int_in"
    return parse


#: ``type=`` of a count (cycles, operators).
parse_count = int_in(1, MAX_COUNT, f"an integer >= 1 (at most {MAX_COUNT})")
#: ``type=`` of a number of local worker processes.
parse_workers = int_in(1, MAX_WORKERS, f"an integer >= 1 (at most {MAX_WORKERS})")
#: ``type=`` of a random seed.
parse_seed = int_in(0, MAX_SEED, "an integer >= 0 (at most 2**63 - 1)")


def parse_positive_float(text: str) -> float:
    """``type=`` of a finite number > 0 (durations, rates, timeouts)."""
    try:
        value = float(text)
    except ValueError:
        raise _fail(f"expected a finite number > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise _fail(f"expected a finite number > 0, got {text!r}")
    return value


#: URL schemes an LCM URL may have (DrakeLcm's: UDP multicast, or in-process).
LCM_SCHEMES = ("udpm://", "memq://")


def parse_lcm_url(text: str) -> str:
    """``type=`` of an LCM URL: ``udpm://GROUP:PORT[?ttl=N]`` or ``memq://``."""
    if not text.startswith(LCM_SCHEMES) or (text.startswith("udpm://") and ":" not in text[7:]):
        raise _fail(
            f"expected an LCM URL udpm://GROUP:PORT[?ttl=N] (e.g. "
            f"udpm://239.255.76.67:7667?ttl=0) or memq://, got {text!r}"
        )
    return text


def parse_port(text: str) -> int:
    """``type=`` of a Meshcat port: 0 (any free port) or an integer in [1024, 65535]."""
    low, high = PORT_RANGE
    desc = f"0 (any free port) or an integer in [{low}, {high}]"
    value = _int(text, desc)
    if value != 0 and not low <= value <= high:
        raise _fail(f"expected {desc}, got {text!r}")
    return value


def parse_operator(text: str) -> str:
    """``type=`` of an operator spec: ``skilled``, ``skilled_practice`` or ``novice:SEED``
    (SEED: a seed)."""
    from sc_drake.operators.specs import SPEC_GRAMMAR, parse_spec

    try:
        _, seed = parse_spec(text)
    except ValueError:
        raise _fail(f"expected {SPEC_GRAMMAR}, got {text!r}") from None
    if seed is not None and seed > MAX_SEED:
        raise _fail(f"expected {SPEC_GRAMMAR} (at most 2**63 - 1), got {text!r}")
    return text


def _path(text: str) -> Path:
    if not text or "\x00" in text:
        raise _fail(f"expected a path, got {text!r}")
    return Path(text)


def parse_input_file(text: str) -> str:
    """``type=`` of an input file: it exists, is a regular file, is readable and not empty."""
    p = _path(text)
    try:
        if not p.exists():
            raise _fail(f"expected an existing file, got {text!r} (no such file)")
        if not p.is_file():
            raise _fail(f"expected a file, got {text!r} (not a regular file)")
        if p.stat().st_size == 0:
            raise _fail(f"expected a non-empty file, got {text!r} (the file is empty)")
        if not os.access(p, os.R_OK):
            raise _fail(f"expected a readable file, got {text!r} (permission denied)")
    except OSError as err:
        raise _fail(f"expected a readable file, got {text!r} ({err.strerror or err})") from None
    return text


def _creatable_dir(p: Path, text: str, what: str = "a creatable folder") -> None:
    """Raise unless folder ``p`` exists (a writable folder) or could be created."""
    try:
        probe, missing = p, []
        while not probe.exists():
            if probe.is_symlink():
                raise _fail(f"expected {what}, got {text!r} (broken link {probe})")
            parent = probe.parent
            if parent == probe:
                break
            missing.append(probe.name)
            probe = parent
        if not probe.is_dir():
            raise _fail(f"expected {what}, got {text!r} ({probe} is not a folder)")
        name_max = os.pathconf(probe, "PC_NAME_MAX") if hasattr(os, "pathconf") else 255
        if any(len(os.fsencode(m)) > name_max for m in missing):
            raise _fail(f"expected {what}, got {text!r} (a name is too long)")
        # permission bits do not tell (root, read-only or virtual file systems): try it, in a
        # temporary entry removed at once
        tempfile.TemporaryDirectory(dir=probe, prefix=".sc_drake_check_").cleanup()
    except OSError as err:
        raise _fail(f"expected {what}, got {text!r} ({err.strerror or err})") from None


def parse_output_dir(text: str) -> str:
    """``type=`` of an output folder: an existing writable folder, or one that can be created."""
    _creatable_dir(_path(text), text)
    return text


def parse_output_file(text: str) -> str:
    """``type=`` of an output file: not a folder, and its folder exists or can be created."""
    p = _path(text)
    try:
        if p.is_dir():
            raise _fail(f"expected a file name, got {text!r} (a folder)")
        if p.exists() and not os.access(p, os.W_OK):
            raise _fail(f"expected a writable file, got {text!r} (permission denied)")
    except OSError as err:
        raise _fail(f"expected a writable file, got {text!r} ({err.strerror or err})") from None
    _creatable_dir(p.parent, text, "a file in a creatable folder")
    return text


def split_scheduler(text: str) -> tuple[str, int]:
    """(host, port) of ``[tcp://|tls://]HOST:PORT`` (IPv6 hosts in brackets).

    Raises:
        argparse.ArgumentTypeError: any other form.
    """
    desc = "a scheduler address tcp://HOST:PORT"
    addr = text.strip()
    scheme, sep, rest = addr.partition("://")
    if not sep:
        scheme, rest = "tcp", addr
    if scheme not in ("tcp", "tls"):
        raise _fail(f"expected {desc} (tcp:// or tls://), got {text!r}")
    rest = rest.rstrip("/")
    if rest.startswith("["):
        host, close, tail = rest[1:].partition("]")
        if not close or not tail.startswith(":"):
            raise _fail(f"expected {desc}, got {text!r}")
        port_text = tail[1:]
    else:
        host, colon, port_text = rest.rpartition(":")
        if not colon or ":" in host:
            raise _fail(f"expected {desc}, got {text!r}")
    ok_host = host and host.isascii() and all(c.isalnum() or c in ".-_:" for c in host)
    if not ok_host or not port_text.isascii() or not port_text.isdigit():
        raise _fail(f"expected {desc}, got {text!r}")
    port = int(port_text)
    if not 1 <= port <= 65535:
        raise _fail(f"expected {desc} with PORT in [1, 65535], got {text!r}")
    return host, port


def probe_tcp(host: str, port: int, timeout: float = SCHEDULER_TIMEOUT_S) -> str | None:
    """None if ``host:port`` accepts a TCP connection within ``timeout`` s, else the reason.

    Name resolution has no timeout of its own in the socket API, so the whole probe runs in a
    daemon thread that is given ``timeout`` s.
    """
    outcome: list[str | None] = []

    def attempt() -> None:
        try:
            with socket.create_connection((host, port), timeout=timeout):
                outcome.append(None)
        except OSError as err:
            outcome.append(err.strerror or str(err) or type(err).__name__)
        except Exception as err:  # idna / unicode errors of odd host names
            outcome.append(str(err) or type(err).__name__)

    worker = threading.Thread(target=attempt, daemon=True, name="scheduler-probe")
    worker.start()
    worker.join(timeout)
    if not outcome:
        return f"no answer within {timeout:g} s"
    return outcome[0]


def parse_scheduler(text: str) -> str:
    """``type=`` of a Dask scheduler address that accepts a TCP connection (see the module)."""
    host, port = split_scheduler(text)
    reason = probe_tcp(host, port, SCHEDULER_TIMEOUT_S)
    if reason is not None:
        raise _fail(
            f"expected a reachable scheduler tcp://HOST:PORT (probed for {SCHEDULER_TIMEOUT_S:g}"
            f" s), got {text!r} ({reason})"
        )
    return text


def check(parse, value: str, name: str) -> object:
    """``parse(value)``, its error raised as :class:`CheckError` ``"NAME: message"``."""
    try:
        return parse(value)
    except argparse.ArgumentTypeError as err:
        raise CheckError(f"{name}: {err}") from None


def format_parser_error(message: str) -> str:
    """argparse's error message as ``--arg: expected ..., got X`` (one line)."""
    text = " ".join(message.split())
    m = re.fullmatch(r"argument (\S+): (.*)", text)
    if m is None:
        m = re.fullmatch(r"the following arguments are required: (.*)", text)
        if m is not None:
            return f"{m.group(1)}: expected a value (required), got none"
        return text
    name, rest = m.group(1), m.group(2)
    choice = re.fullmatch(r"invalid choice: (.*) \(choose from (.*)\)", rest)
    if choice is not None:
        options = ", ".join(s.strip().strip("'") for s in choice.group(2).split(","))
        return f"{name}: expected one of {options}, got {choice.group(1)}"
    rest = re.sub(r"not allowed with argument (\S+)", r"not allowed with \1", rest)
    if rest == "expected one argument":
        rest = "expected a value, got none"
    return f"{name}: {rest}"
