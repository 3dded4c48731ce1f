"""The interface contract of the node graph: topic and service names, QoS, typed records.

A leaf like description: the logger and the bridges import it.
"""
from nao_walk.interfaces.records import (GAIT_STATES, GaitCommandRecord, LipmRecord, Record,
                                         RecordCodec, RecordError, TargetsRecord)

__all__ = ['GAIT_STATES', 'GaitCommandRecord', 'LipmRecord', 'Record', 'RecordCodec',
           'RecordError', 'TargetsRecord']
