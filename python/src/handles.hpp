// What flexjoint.Model and flexjoint.Robot hold: a model with its own buffers, and a robot with
// its model's (so that robot.model is one object, not a copy per access).
#pragma once

#include "flex/model/data.hpp"
#include "flex/model/model.hpp"
#include "flex/robot/robot.hpp"

namespace flex::python {

struct ModelHandle {
  explicit ModelHandle(model::Model m) : model(std::move(m)), data(model) {}
  ModelHandle(const ModelHandle& other) : model(other.model), data(model) {}
  model::Model model;
  model::Data data;
};

struct RobotHandle {
  explicit RobotHandle(robot::Robot r) : robot(std::move(r)), model(robot.model) {}
  robot::Robot robot;
  ModelHandle model;
};

}  // namespace flex::python
