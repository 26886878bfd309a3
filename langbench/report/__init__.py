"""Looking at results: a static report site over evaluation runs, and a paired comparison of two runs.

runs.py reads run directories (`evaluate --log-dir`); compare.py tests two runs over the same episodes
against each other; paper.py holds the paper's published rows; figures.py draws the charts and lays out
the routes; pages.py renders the pages from templates/ (Jinja2, autoescaped); site.py writes the site.
"""
