"""YAML read strictly: PyYAML's safe loader with duplicate keys refused (YAML 1.2 requires unique
keys) and bounds on nesting depth and on the size of the document once its aliases are expanded
(a few hundred bytes of nested aliases expand to billions of nodes)."""

from __future__ import annotations

import reprlib
from typing import Any, Iterator

import yaml
from yaml.nodes import MappingNode, Node, SequenceNode

#: Deepest nesting of collections (a JointTrajectory needs 4).
MAX_DEPTH = 64
#: Most nodes of a document with its aliases expanded.
MAX_NODES = 10_000_000

_short = reprlib.Repr()
_short.maxstring = 40
_short.maxother = 40


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses duplicate keys, nesting deeper than :data:`MAX_DEPTH` and
    documents whose aliases expand beyond :data:`MAX_NODES` nodes (each with a ``YAMLError``
    that names the line)."""

    def __init__(self, stream: Any) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise yaml.composer.ComposerError(None, None, f"collections nest deeper than {MAX_DEPTH} levels", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self) -> Node:
        node = super().compose_document()
        _check_expansion(node)
        return node

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:
                continue  # an unhashable key: the base class says so
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark, f"found duplicate key {_short.repr(key)}", key_node.start_mark
                )
        return super().construct_mapping(node, deep=deep)


def _check_expansion(root: Node) -> None:
    """Refuses a document whose aliases expand beyond MAX_NODES nodes, or refer to themselves."""
    sizes: dict[int, int] = {}
    stack: list[tuple[Node, bool]] = [(root, False)]
    open_nodes: set[int] = set()
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_nodes.discard(key)
            sizes[key] = min(MAX_NODES + 1, 1 + sum(sizes[id(c)] for c in _children(node)))
            if sizes[key] > MAX_NODES:
                raise yaml.composer.ComposerError(
                    None, None, f"expands to more than {MAX_NODES} nodes (aliases nested in aliases)", node.start_mark
                )
            continue
        if key in sizes:
            continue
        if key in open_nodes:
            raise yaml.composer.ComposerError(None, None, "an alias refers to a node that contains it", node.start_mark)
        open_nodes.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in sizes)


def _children(node: Node) -> Iterator[Node]:
    if isinstance(node, SequenceNode):
        yield from node.value
    elif isinstance(node, MappingNode):
        for key, value in node.value:
            yield key
            yield value


def load_all(text: str) -> list[Any]:
    """Every document of ``text``, read with :class:`StrictLoader` (raises ``yaml.YAMLError``)."""
    return list(yaml.load_all(text, Loader=StrictLoader))
