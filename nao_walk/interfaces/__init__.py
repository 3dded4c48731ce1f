"""The interface contract of the node graph: topic and service names, QoS, typed message layouts.

A leaf like description: the logger and the bridges import it.
"""

__all__ = []
