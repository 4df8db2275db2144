// The example joint-space PD (joint_pd.hpp) registered by name in the tool: select it in a
// scenario with `controller: {name: joint_pd, params: {r: 0.3, kp: 20, kd: 0.5}}`.
#include "joint_pd.hpp"

namespace {

const bool kRegistered =
    baleka::register_controller("joint_pd", [](const baleka::ControllerSpec& s) {
      return std::unique_ptr<baleka::Controller>(new baleka_examples::JointPdController(s));
    });

}  // namespace
