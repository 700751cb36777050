// A model with its own buffers: what flexjoint.Model holds (shared by the robot's binding).
#pragma once

#include "flex/model/data.hpp"
#include "flex/model/model.hpp"

namespace flex::python {

struct ModelHandle {
  explicit ModelHandle(model::Model m) : model(std::move(m)), data(model) {}
  ModelHandle(const ModelHandle& other) : model(other.model), data(model) {}
  model::Model model;
  model::Data data;
};

}  // namespace flex::python
