#include <iostream>

int main() {
  std::cout << "gaitlab " << GAITLAB_VERSION << "\n";
  return 0;
}
