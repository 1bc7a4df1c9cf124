// SPDX-License-Identifier: Apache-2.0
#pragma once
// Where the installed data is (mission dictionaries), found from the executable's own
// location, so that an installed, unpacked or relocated package works as it is.

#include <filesystem>
#include <optional>

namespace staracc {

// $STARACC_DATA_DIR when set, else <directory of the executable>/../share/staracc when
// it exists (/usr/bin/staracc finds /usr/share/staracc; a package unpacked under any
// root finds its own share/). Nothing otherwise, e.g. for build/staracc in a checkout.
std::optional<std::filesystem::path> data_dir();

}  // namespace staracc
