"""The RMB paper's experiment (Kabir et al.): its datasets and map generators, the runner, the
results database, the selection of n (Eqs. 5-9) and the report with its tables and figures.

Nothing in rmbcore imports this package but the command line (:mod:`rmbcore.cli`) and the
public name :func:`rmbcore.generate`; it imports what it needs from the layers below
(docs/design.md §1). It imports none of its modules itself, so importing one stays cheap.
"""
