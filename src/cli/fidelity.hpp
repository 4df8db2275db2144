// The text of docs/fidelity.md, computed by running the committed scenarios.
#pragma once

#include <string>

std::string fidelity_markdown();
