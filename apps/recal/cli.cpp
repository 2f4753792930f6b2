#include "cli.hpp"

#include <iostream>

#include "recal/core/error.hpp"

namespace recal::cli {

int run_guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const recal::Error& e) {
    std::cerr << e.what() << '\n';
    return e.kind() == ErrorKind::kRuntime ? kExitRejected : kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "[recal] out of memory\n";
    return kExitRejected;
  } catch (const std::exception& e) {
    std::cerr << "[recal] unexpected error: " << e.what() << '\n';
    return kExitRejected;
  }
}

void print_json(const nlohmann::json& value) { std::cout << value.dump(2) << std::endl; }

}  // namespace recal::cli
