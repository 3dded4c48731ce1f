"""The scenario runner `nao_scenario`: starts the node graph as processes, plays a timeline
of commands and pushes, records and reports.
"""
