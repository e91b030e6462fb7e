#pragma once
/// @file
/// EXPECT_CONFIG_ERROR(statement, field, rule): `statement` must throw vtp::ConfigError
/// naming parameter `field` (e.field()) and saying `rule` (a substring of e.what()), so a
/// test of one rule fails when another rule is what threw.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "pipeline/config_error.h"

#define EXPECT_CONFIG_ERROR(statement, field_name, rule_text)                            \
  do {                                                                                   \
    try {                                                                                \
      statement;                                                                         \
      ADD_FAILURE() << "expected ConfigError(" << (field_name) << ") from: " #statement; \
    } catch (const ::vtp::ConfigError& config_error_) {                                  \
      EXPECT_EQ(config_error_.field(), std::string(field_name)) << config_error_.what(); \
      EXPECT_THAT(std::string(config_error_.what()), ::testing::HasSubstr(rule_text));   \
    }                                                                                    \
  } while (false)
