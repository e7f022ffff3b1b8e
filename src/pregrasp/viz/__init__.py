"""Figures (matplotlib, Agg backend): scene top views, cost fields, plans."""
