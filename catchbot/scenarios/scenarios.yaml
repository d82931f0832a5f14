# Named catch scenarios (catchbot.scenario.Scenario). `Defaults` is the thesis's set-up; the
# others change one thing each. Load with catchbot.scenario.load_scenario(name).
Defaults: {}

PointContact:
  contact:
    model: point

ThesisIk:
  ik:
    method: thesis

FineStep:
  plant:
    time_step: 0.00025
