#include <advpr/error.hpp>

namespace advpr {

Error::~Error() = default;  // the key function: Error's vtable is emitted here only

}  // namespace advpr
