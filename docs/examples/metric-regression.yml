# A lab's CI job that fails when the eq. 1 labels of its recorded grasps change
# (README, "Regression-testing metric behaviour"). Copy to .github/workflows/ and adapt the paths.
name: metric-regression
on: [push, pull_request]
jobs:
  metric-regression:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with: {python-version: "3.11"}
      - run: pip install bayesgrasp
      # exit 1 (and the report of every image that moved) when a class or a score moved
      - run: bayesgrasp metric grasps.h5 --expect metric_expected.json
      # pin the cell too: the same trial must keep its outcome
      - run: bayesgrasp trial --object box --u 199.5 --v 149.5 --angle-deg 0 --seed 1 --expect trial_expected.json
