"""Command-line tools that are not nodes (`nao_model_info`).
"""
