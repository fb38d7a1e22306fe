"""The analytic suite (scripts/analytic_suite.py): its cases and its report."""
