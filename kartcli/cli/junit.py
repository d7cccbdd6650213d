"""JUnit XML, the test-report format CI systems read (GitLab, Jenkins, GitHub Actions reporters).

The elements and attributes are those of the schema Jenkins validates
against (the xunit plugin's ``junit-10.xsd``), which GitLab's and the GitHub
Actions reporters' readers also accept: ``testsuites`` of ``testsuite``
(``name``, ``tests``, ``failures``, ``errors``, ``skipped``, ``time``,
``file``; ``properties``), of ``testcase`` (``name``, ``classname``,
``time``), with a ``failure`` (``message``, ``type``, text) when it failed, or an
``error`` (the same) when it could not be run.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

#: Characters XML 1.0 does not allow in a document, even escaped.
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


@dataclass(frozen=True)
class Failure:
    """Why a test case failed, or could not be run: a one-line ``message`` and the
    details."""

    message: str
    details: str = ""
    kind: str = "failure"  #: the ``type`` attribute


@dataclass(frozen=True)
class TestCase:
    """One ``<testcase>``: a requirement on one config, failed when ``failure`` is given;
    a problem that stopped the run when ``error`` is."""

    name: str
    classname: str
    time: float = 0.0  #: s
    failure: Failure | None = None
    error: Failure | None = None


@dataclass(frozen=True)
class TestSuite:
    """One ``<testsuite>``: its cases, the file they come from and its properties."""

    name: str
    cases: list[TestCase]
    file: str | None = None
    properties: dict[str, str] = field(default_factory=dict)

    @property
    def failures(self) -> int:
        """The number of cases that failed."""
        return sum(case.failure is not None for case in self.cases)

    @property
    def errors(self) -> int:
        """The number of cases that could not be run."""
        return sum(case.error is not None for case in self.cases)

    @property
    def time(self) -> float:
        """The cases' times added up, s."""
        return sum(case.time for case in self.cases)


def to_xml(name: str, suites: list[TestSuite]) -> str:
    """The suites as a JUnit XML document (UTF-8, with its declaration)."""
    from xml.etree import ElementTree as ET

    root = ET.Element(
        "testsuites",
        name=_text(name),
        tests=str(sum(len(s.cases) for s in suites)),
        failures=str(sum(s.failures for s in suites)),
        errors=str(sum(s.errors for s in suites)),
        time=_seconds(sum(s.time for s in suites)),
    )
    for suite in suites:
        attributes = {
            "name": _text(suite.name),
            "tests": str(len(suite.cases)),
            "failures": str(suite.failures),
            "errors": str(suite.errors),
            "skipped": "0",
            "time": _seconds(suite.time),
        }
        if suite.file is not None:
            attributes["file"] = _text(suite.file)
        element = ET.SubElement(root, "testsuite", attributes)
        if suite.properties:
            properties = ET.SubElement(element, "properties")
            for key, value in suite.properties.items():
                ET.SubElement(properties, "property", name=_text(key), value=_text(value))
        for case in suite.cases:
            testcase = ET.SubElement(
                element,
                "testcase",
                name=_text(case.name),
                classname=_text(case.classname),
                time=_seconds(case.time),
            )
            for tag, problem in (("error", case.error), ("failure", case.failure)):
                if problem is not None:
                    said = ET.SubElement(
                        testcase, tag, message=_text(problem.message), type=_text(problem.kind)
                    )
                    said.text = _text(problem.details)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def _text(text: str) -> str:
    """Text fit for XML 1.0: a character it cannot hold (an escape in a file name) as ``\\x1b``."""
    return _NOT_XML.sub(lambda m: repr(m[0])[1:-1], text)


def _seconds(time: float) -> str:
    return f"{time:.6f}"
