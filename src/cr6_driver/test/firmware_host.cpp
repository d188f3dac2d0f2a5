// Host harness for the sonar board's framing: reads "left front right" per line from
// stdin (cm, or -1 for no echo, -2 for a fault) and prints the board's line for each.
#include <cstdio>

#include "sonar_line.h"

int main() {
  int left, front, right;
  char line[SONAR_LINE_MAX];
  while (std::scanf("%d %d %d", &left, &front, &right) == 3) {
    sonar_line(line, (int16_t)left, (int16_t)front, (int16_t)right);
    std::fputs(line, stdout);
  }
  return 0;
}
