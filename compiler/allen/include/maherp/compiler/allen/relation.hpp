// The interval algebra as the consistency engine names it: the base library's (maherp::allen).
#pragma once

#include "maherp/allen/relation.hpp"

namespace maherp::compiler::allen {

using maherp::allen::algebra;
using maherp::allen::algebra_tables;
using maherp::allen::basic;
using maherp::allen::basic_count;
using maherp::allen::compose;
using maherp::allen::converse;
using maherp::allen::long_name;
using maherp::allen::name_style;
using maherp::allen::parse_basic;
using maherp::allen::parse_relation;
using maherp::allen::relation;
using maherp::allen::relation_between;
using maherp::allen::short_name;
using maherp::allen::to_string;

}  // namespace maherp::compiler::allen
