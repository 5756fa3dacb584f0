"""Environments, their oracle experts, key maps and decision rates."""
