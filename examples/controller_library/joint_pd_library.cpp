// The example joint-space PD (../joint_pd.hpp) as a controller library: built against an
// installed baleka (this folder's CMakeLists.txt) and run by a scenario's
// `controller.library: PATH` without rebuilding the tool (docs/controllers.md).
#include "baleka/control/controller_library.hpp"
#include "joint_pd.hpp"

BALEKA_CONTROLLER_LIBRARY(baleka_examples::JointPdController)
