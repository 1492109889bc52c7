"""The study behind the results (not installed): ``python -m study paper`` from the repository
root reproduces the paper's study; see study/README.md."""
