// Serialisation of a SacAgent (all networks, Adam moments, entropy coefficient) for checkpoints.
#pragma once

#include "common/binary_io.hpp"
#include "sac/sac_agent.hpp"

namespace evade::sac {

void save_agent(const SacAgent<float>& agent, BinaryWriter* w);
// The agent must have been built with the same options (shapes are checked).
void load_agent(SacAgent<float>* agent, BinaryReader* r);

}  // namespace evade::sac
