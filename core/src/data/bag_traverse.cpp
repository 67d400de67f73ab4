// The kernel's side of data/bag_traverse.hpp: loads libadvpr_rosbag (built
// where Debian's ROS packages are) the first time a manifest names a bag.
#include "data/bag_traverse.hpp"

#include <advpr/error.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <mutex>

namespace advpr {

namespace {

using UnpackFn = int(const BagSpec*, const std::filesystem::path*, const std::string*, UnpackedBag*, std::string*);

boost::dll::fs::path modulePath() {
  return boost::dll::this_line_location().parent_path() / "libadvpr_rosbag.so";
}

UnpackFn* unpacker(const std::string& where, const BagSpec& spec) {
  static boost::dll::shared_library library;
  static UnpackFn* unpack = nullptr;
  static std::string why;
  static std::once_flag once;
  std::call_once(once, [] {
    boost::dll::fs::error_code error;
    if (!boost::dll::fs::exists(modulePath(), error)) return;
    library.load(modulePath(), error, boost::dll::load_mode::rtld_lazy);
    if (error || !library.has("advpr_unpack_bag")) {
      why = error ? error.message() : "it lacks advpr_unpack_bag";
      return;
    }
    unpack = &library.get<UnpackFn>("advpr_unpack_bag");
  });
  if (!unpack && why.empty())
    fail("{}: '{}' is a ROS bag, and this advpr was built without librosbag; install librosbag-dev, "
         "libsensor-msgs-dev and libnav-msgs-dev (scripts/install-deps.sh does) and build again", where,
         spec.bag.string());
  if (!unpack)
    fail("{}: cannot load advpr's ROS bag module '{}' ({}); rebuild or reinstall advpr", where,
         modulePath().string(), why);
  return unpack;
}

}  // namespace

UnpackedBag unpackBag(const BagSpec& spec, const std::filesystem::path& cache_dir, const std::string& where) {
  UnpackFn* unpack = unpacker(where, spec);
  UnpackedBag out;
  std::string error;
  if (unpack(&spec, &cache_dir, &where, &out, &error) != 0) fail("{}", error);
  return out;
}

}  // namespace advpr
