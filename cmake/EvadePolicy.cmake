# evade_add_policy(TARGET <target> MODEL <file.safetensors> [NAME <identifier>]
#                  [SAFETY_FILTER [SAFETY_FILTER_PARAMS <params.json>]]
#                  [ARITHMETIC strict|fma] [PANEL_WIDTH <n>])
#
# Generates the inference code of a policy model file at build time with evade-codegen and makes
# <target> a static library of it, linking evade::runtime. Code includes "<NAME>.hpp" (and, in
# tests, "<NAME>_golden.hpp"); everything is in namespace <NAME>. NAME defaults to <target>.
# The code is regenerated whenever the model file, the parameter file or the generator changes.
# SAFETY_FILTER: controller_step() runs the predictive safety filter on the policy's command
# (evade-codegen --safety-filter), with the parameters of SAFETY_FILTER_PARAMS or, without it, the
# runtime's defaults (= models/safety_filter.json). ARITHMETIC: evade-codegen --arithmetic (the
# dense layers' multiply-add, docs/arithmetic.md; default strict); PANEL_WIDTH: --panel-width
# (outputs per weight panel, default 32; the bits do not depend on it). Works in the evade tree and, after
# find_package(evade), in any other project (docs/codegen.md).
function(evade_add_policy)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "SAFETY_FILTER" "TARGET;MODEL;NAME;SAFETY_FILTER_PARAMS;ARITHMETIC;PANEL_WIDTH" "")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "evade_add_policy: unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_TARGET OR NOT ARG_MODEL)
    message(FATAL_ERROR "evade_add_policy: TARGET and MODEL are required")
  endif()
  if(NOT ARG_NAME)
    set(ARG_NAME ${ARG_TARGET})
  endif()
  if(ARG_SAFETY_FILTER_PARAMS AND NOT ARG_SAFETY_FILTER)
    message(FATAL_ERROR "evade_add_policy: SAFETY_FILTER_PARAMS needs SAFETY_FILTER")
  endif()
  # evade-codegen checks the name fully (keywords, reserved names); this catches typos early.
  if(NOT ARG_NAME MATCHES "^[A-Za-z][A-Za-z0-9_]*$")
    message(FATAL_ERROR "evade_add_policy: NAME '${ARG_NAME}' is not a C++ identifier "
                        "(give NAME when the target name is not one)")
  endif()
  if(NOT TARGET evade::evade-codegen)
    message(FATAL_ERROR "evade_add_policy: the evade::evade-codegen target is missing "
                        "(call find_package(evade) first)")
  endif()

  get_filename_component(model "${ARG_MODEL}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  set(dir "${CMAKE_CURRENT_BINARY_DIR}/evade_policy/${ARG_TARGET}")
  set(outputs "${dir}/${ARG_NAME}.hpp" "${dir}/${ARG_NAME}.cpp" "${dir}/${ARG_NAME}_golden.hpp")
  set(filter_args "")
  set(filter_depends "")
  if(ARG_SAFETY_FILTER)
    set(filter_args --safety-filter)
    if(ARG_SAFETY_FILTER_PARAMS)
      get_filename_component(params "${ARG_SAFETY_FILTER_PARAMS}" ABSOLUTE
                             BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
      list(APPEND filter_args --safety-filter-params "${params}")
      set(filter_depends "${params}")
    endif()
  endif()
  set(variant_args "")
  if(ARG_ARITHMETIC)
    if(NOT ARG_ARITHMETIC MATCHES "^(strict|fma)$")
      message(FATAL_ERROR "evade_add_policy: ARITHMETIC '${ARG_ARITHMETIC}' is not strict or fma")
    endif()
    list(APPEND variant_args --arithmetic ${ARG_ARITHMETIC})
  endif()
  if(ARG_PANEL_WIDTH)
    list(APPEND variant_args --panel-width ${ARG_PANEL_WIDTH})
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${dir}"
    COMMAND "$<TARGET_FILE:evade::evade-codegen>" "${model}" --name "${ARG_NAME}" --out "${dir}"
            ${filter_args} ${variant_args}
    DEPENDS "${model}" ${filter_depends} evade::evade-codegen
    COMMENT "evade-codegen: ${ARG_NAME} from ${ARG_MODEL}"
    VERBATIM)

  add_library(${ARG_TARGET} STATIC "${dir}/${ARG_NAME}.cpp" "${dir}/${ARG_NAME}.hpp")
  target_include_directories(${ARG_TARGET} PUBLIC "$<BUILD_INTERFACE:${dir}>")
  target_link_libraries(${ARG_TARGET} PUBLIC evade::runtime)
  target_compile_features(${ARG_TARGET} PUBLIC cxx_std_17)
  if(NOT ARG_ARITHMETIC)
    set(ARG_ARITHMETIC strict)
  endif()
  set_target_properties(${ARG_TARGET} PROPERTIES EVADE_POLICY_NAME "${ARG_NAME}"
                                                 EVADE_POLICY_DIR "${dir}"
                                                 EVADE_POLICY_ARITHMETIC "${ARG_ARITHMETIC}")
endfunction()
