// The firmware (firmware/) in the loop, for `evade eval`:
//   firmware:MODEL.safetensors,PARAMS.json[,clearance=M][,hold=N][,filter[=FILTER.json]]
// The same application code as on the robot (firmware_cycle: generated policy, supervisor, APF
// fallback) with the host SIL HAL. The firmware is compiled with the generated code of the
// shipped model in the fma arithmetic (firmware/CMakeLists.txt), so MODEL must be that model (its
// content hash is checked) and an arithmetic= option must name the compiled one; episode by
// episode the outcomes equal `policy+apf:MODEL,PARAMS[,...],arithmetic=fma`
// (tests/test_firmware_sil.cpp). `filter`
// enables the safety filter between the policy and the supervisor (FirmwareConfig::filter), with
// FILTER.json's parameters or the defaults (= models/safety_filter.json); with the defaults the
// outcomes equal `supervised:policy+filter:MODEL,PARAMS[,...]`.
#pragma once

#include <memory>
#include <string>

#include "controllers/controller.hpp"
#include "evade/firmware/firmware.hpp"
#include "sil_hal.hpp"

namespace evade {

class FirmwareController : public Controller {
 public:
  explicit FirmwareController(const firmware::FirmwareConfig& config);
  void reset() override;
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;
  const firmware::FirmwareState& state() const { return *state_; }

 private:
  firmware::FirmwareConfig config_;
  std::unique_ptr<firmware::FirmwareState> state_;  // ~4 KB: a static object on the robot
  firmware::SilHal hal_;
  uint32_t cycle_ = 0;
};

// Returns false if `spec` is not "firmware:..."; otherwise its configuration, or
// std::invalid_argument naming the part that is wrong (syntax, parameter file, a model other than
// the compiled one). evade-ur configures the firmware on a robot with it.
bool parse_firmware_spec(const std::string& spec, firmware::FirmwareConfig* out);

// As parse_firmware_spec, with a factory of FirmwareControllers of that configuration.
bool make_firmware_factory(const std::string& spec, ControllerFactory* out);

// The firmware configuration for an APF parameter file, the clearance rule and the obstacle
// watchdog [s] (as policy+apf; obstacle_age <= 0 keeps SupervisorConfig's).
firmware::FirmwareConfig firmware_config(const std::string& apf_params, float apf_clearance,
                                         int apf_hold_cycles, double obstacle_age = -1.0);

}  // namespace evade
