"""Export a container's structure to Mermaid (stateDiagram-v2) and Graphviz DOT text.

Both work from :meth:`Container.structure`, the same plain data any viewer gets, so what is
drawn is what the engine runs. Outcomes of a container are drawn as its exit nodes; a nested
container's transitions leave from its exit nodes, so every edge in the picture is one the
engine can take. The implicit ``preempted`` outcome, which every state has and which always
propagates upwards, is left out to keep the pictures readable.
"""

from __future__ import annotations

import re
from typing import Any

from top_app.engine.container import Container
from top_app.engine.state import PREEMPTED


def _ident(path: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", path.replace("/", "__"))


def _child_edges(node: dict[str, Any]) -> list[tuple[str, str, str]]:
    """(child label, outcome, target) edges of one container node, whatever its type."""
    edges = []
    for label, child in node["children"].items():
        if "transitions" in child:
            edges += [(label, o, t) for o, t in child["transitions"].items()]
    if node["type"] == "Iterator":
        body = next(iter(node["children"]))
        edges += [(body, o, body) for o in node["loop_outcomes"]]
        edges += [(body, o, t) for o, t in node["break_outcomes"].items()]
    return edges


def _exits(node: dict[str, Any]) -> list[str]:
    return [o for o in node["outcomes"] if o != PREEMPTED]


def _entry_of(node: dict[str, Any]) -> list[str]:
    if node.get("initial"):
        return [node["initial"]]
    return list(node["children"])  # Concurrence: all start; Iterator: its body


def to_mermaid(machine: Container) -> str:
    """Mermaid ``stateDiagram-v2`` text of the whole hierarchy."""
    lines = ["stateDiagram-v2"]

    def out_id(path: str, outcome: str) -> str:
        return _ident(f"{path}/{outcome}") + "__out"

    def emit(node: dict[str, Any], indent: str) -> None:
        path = node["path"]
        for entry in _entry_of(node):
            lines.append(f"{indent}[*] --> {_ident(path + '/' + entry)}")
        for label, child in node["children"].items():
            cid = _ident(child["path"])
            if "children" in child:
                lines.append(f'{indent}state "{label}" as {cid} {{')
                emit(child, indent + "  ")
                lines.append(f"{indent}}}")
            else:
                lines.append(f'{indent}state "{label}" as {cid}')
        for outcome in _exits(node):
            lines.append(f'{indent}state "{outcome}" as {out_id(path, outcome)}')
        for label, outcome, target in _child_edges(node):
            src_child = node["children"][label]
            src = _ident(src_child["path"])
            dst = _ident(f"{path}/{target}") if target in node["children"] else out_id(path, target)
            lines.append(f"{indent}{src} --> {dst} : {outcome}")
        if node["type"] == "Concurrence":
            for outcome, req in node["outcome_map"].items():
                cond = ", ".join(f"{c}={o}" for c, o in req.items())
                lines.append(f"{indent}note right of {out_id(path, outcome)} : when {cond}")

    structure = machine.structure()
    lines.append(f'state "{structure["label"]}" as {_ident(structure["path"])} {{')
    emit(structure, "  ")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_dot(machine: Container) -> str:
    """Graphviz DOT text; nested containers are clusters with their outcomes as exit nodes."""
    lines = [
        "digraph state_machine {",
        "  compound=true; rankdir=TB;",
        '  node [shape=box, style="rounded,filled", fillcolor="#eef3fb", fontname="Helvetica"];',
    ]

    def out_id(path: str, outcome: str) -> str:
        return '"' + f"{path}/{outcome}" + ':out"'

    def node_id(node: dict[str, Any], label: str) -> str:
        child = node["children"][label]
        if "children" in child:  # edges into a cluster land on its entry
            return node_id(child, _entry_of(child)[0])
        return f'"{child["path"]}"'

    def emit(node: dict[str, Any], indent: str) -> None:
        path = node["path"]
        lines.append(f'{indent}subgraph "cluster_{path}" {{')
        lines.append(f'{indent}  label="{node["label"]} ({node["type"]})"; style=rounded;')
        for label, child in node["children"].items():
            if "children" in child:
                emit(child, indent + "  ")
            else:
                lines.append(f'{indent}  "{child["path"]}" [label="{label}"];')
        for outcome in _exits(node):
            lines.append(
                f'{indent}  {out_id(path, outcome)} [label="{outcome}", '
                f'shape=doublecircle, fillcolor="#fdf1d6", fontsize=10];'
            )
        lines.append(f"{indent}}}")
        for label, outcome, target in _child_edges(node):
            child = node["children"][label]
            nested = "children" in child
            src = out_id(child["path"], outcome) if nested else f'"{child["path"]}"'
            if target in node["children"]:
                dst = node_id(node, target)
                target_child = node["children"][target]
                extra = (
                    f', lhead="cluster_{target_child["path"]}"'
                    if "children" in target_child
                    else ""
                )
            else:
                dst, extra = out_id(path, target), ""
            if "children" in child and outcome not in child["outcomes"]:
                continue
            lines.append(f'{indent}{src} -> {dst} [label="{outcome}"{extra}];')

    structure = machine.structure()
    lines.append('  "__start__" [shape=point, width=0.15];')
    emit(structure, "  ")
    for entry in _entry_of(structure):
        lines.append(f'  "__start__" -> {node_id(structure, entry)};')
    lines.append("}")
    return "\n".join(lines) + "\n"
