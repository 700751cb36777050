// A URDF's dynamics at a pose: loads the chain from BASE to TIP (empty: the root, the chain's
// end) and prints M(q), g(q) and J(q) (rows [linear; angular], base frame) as one JSON object.
//
//   model_at_pose ROBOT.urdf [--base LINK] [--tip LINK] [q_1 ... q_n (rad; default 0)]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "flex/model/algorithms.hpp"
#include "flex/model/urdf_loader.hpp"

namespace {

template <typename M>
void print_rows(const char* name, const M& m) {
  std::printf("\"%s\":[", name);
  for (int r = 0; r < m.rows(); ++r) {
    std::printf("%s[", r ? "," : "");
    for (int c = 0; c < m.cols(); ++c) std::printf("%s%.17g", c ? "," : "", m(r, c));
    std::printf("]");
  }
  std::printf("]");
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "usage: model_at_pose ROBOT.urdf [--base LINK] [--tip LINK] [q_1 ... q_n]\n";
  std::string urdf, base, tip;
  std::vector<double> q;
  for (int i = 1; i < argc; ++i) {
    const bool option = !std::strcmp(argv[i], "--base") || !std::strcmp(argv[i], "--tip");
    if (option && i + 1 >= argc) return std::fprintf(stderr, "%s", usage), 2;
    if (!std::strcmp(argv[i], "--base")) base = argv[++i];
    else if (!std::strcmp(argv[i], "--tip")) tip = argv[++i];
    else if (urdf.empty()) urdf = argv[i];
    else {
      char* end = nullptr;
      q.push_back(std::strtod(argv[i], &end));
      if (end == argv[i] || *end != '\0') return std::fprintf(stderr, "model_at_pose: '%s' is not a number (rad)\n", argv[i]), 2;
    }
  }
  if (urdf.empty()) return std::fprintf(stderr, "%s", usage), 2;
  try {
    const flex::model::Model model = flex::model::load_urdf(urdf, base, tip);
    if (!q.empty() && static_cast<int>(q.size()) != model.n) {
      return std::fprintf(stderr, "model_at_pose: %d joints, %zu positions given\n", model.n, q.size()), 2;
    }
    flex::model::VectorJ qv = flex::model::VectorJ::Zero(model.n);
    for (int i = 0; i < static_cast<int>(q.size()); ++i) qv[i] = q[static_cast<std::size_t>(i)];
    flex::model::Data data(model);
    std::printf("{\"joints\":%d,", model.n);
    print_rows("M", flex::model::crba(model, data, qv));
    std::printf(",");
    print_rows("g", flex::model::gravity(model, data, qv).transpose());
    std::printf(",");
    print_rows("J", flex::model::jacobian(model, data, qv));
    std::printf("}\n");
  } catch (const std::exception& e) {
    return std::fprintf(stderr, "model_at_pose: %s\n", e.what()), 1;
  }
  return 0;
}
