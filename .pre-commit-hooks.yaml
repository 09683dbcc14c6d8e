# pre-commit hooks of baxter-dh-cli (https://pre-commit.com): docs/ci.md, "pre-commit".
# The check converts every robot of the config file again and compares the outputs with the
# committed ones (exit 1 on a difference); it writes nothing. Name your config file in `args`
# (a models.toml, or a pyproject.toml with a [tool.baxter-dh] table).
- id: baxter-dh-check
  name: DH models are in step with the URDFs (baxter-dh --check)
  description: Regenerate the DH models a baxter-dh config names and compare them with the committed files.
  entry: baxter-dh convert --check
  args: [--config, pyproject.toml]
  language: python
  pass_filenames: false
  always_run: true
  require_serial: true
