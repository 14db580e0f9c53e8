# Lint and type-check the staged Python files before each commit, with the tools of the project's
# virtual environment (the hooks are local: no download once .venv exists). The configuration of
# both tools is in pyproject.toml; enable the hooks as the README's "Development" section says.
# WRENCHSET_NO_WARMUP: a commit never waits for the kernels to compile.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check --fix
        entry: env WRENCHSET_NO_WARMUP=1 ./venv-run ruff check --fix
        language: system
        types: [python]
        files: ^(wrenchset|tests|benchmarks)/
      - id: mypy
        name: mypy
        # the whole package, as the test command checks it: a change can break its callers
        entry: env WRENCHSET_NO_WARMUP=1 ./venv-run mypy
        language: system
        types: [python]
        files: ^wrenchset/
        pass_filenames: false
