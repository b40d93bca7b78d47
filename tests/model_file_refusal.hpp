// The model-file tests' check of a refusal: the file read as `name` must be refused with a
// message that starts with "name: " and contains every fragment.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "evade/model_file/model_file_error.hpp"
#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/safetensors.hpp"

namespace model_file_test {

// The refusal (or, after a test failure for an accepted file, an empty error).
inline evade::ModelFileError expect_policy_refused(const evade::SafetensorsFile& file,
                                                   const std::string& name,
                                                   std::initializer_list<std::string> fragments) {
  try {
    evade::policy_from_safetensors(file, name);
  } catch (const evade::ModelFileError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(name + ": ", 0), 0u) << message;
    for (const std::string& fragment : fragments)
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "message lacks \"" << fragment << "\": " << message;
    return error;
  }
  ADD_FAILURE() << "file was accepted";
  return evade::ModelFileError("", "", "");
}

}  // namespace model_file_test
