// The sonar line protocol of cr6_driver (cr6_driver/sonar_line.py), for the board.
//
//   $SONAR,<left>,<front>,<right>*<XX>\r\n
//
// Each reading is whole centimetres (0-999), N for no echo, E for a sensor fault; XX is
// the XOR of every byte between '$' and '*', two upper-case hex digits. Plain C++ with
// no Arduino headers, so the host compiles it too: the driver's tests feed its lines to
// the Python decoder, and the two cannot drift apart.
#ifndef SONAR_LINE_H
#define SONAR_LINE_H

#include <stddef.h>
#include <stdint.h>

// A reading: centimetres, or one of these.
const int16_t SONAR_NO_ECHO = -1;
const int16_t SONAR_FAULT = -2;
const int16_t SONAR_MAX_CM = 999;

// The longest line: "$SONAR,999,999,999*XX\r\n" and a NUL.
const size_t SONAR_LINE_MAX = 26;

static size_t sonar_field(char *out, int16_t reading) {
  if (reading == SONAR_FAULT) { out[0] = 'E'; return 1; }
  if (reading < 0) { out[0] = 'N'; return 1; }
  if (reading > SONAR_MAX_CM) reading = SONAR_MAX_CM;  // the line carries three digits
  char digits[3];
  size_t n = 0;
  do { digits[n++] = (char)('0' + reading % 10); reading /= 10; } while (reading > 0);
  for (size_t k = 0; k < n; k++) out[k] = digits[n - 1 - k];
  return n;
}

// Writes one line for (left, front, right) into out (SONAR_LINE_MAX bytes); returns
// its length, without the NUL that ends it.
static size_t sonar_line(char *out, int16_t left, int16_t front, int16_t right) {
  const int16_t readings[3] = {left, front, right};
  const char *head = "$SONAR";
  size_t n = 0;
  while (*head) out[n++] = *head++;
  for (int k = 0; k < 3; k++) {
    out[n++] = ',';
    n += sonar_field(out + n, readings[k]);
  }
  uint8_t x = 0;
  for (size_t k = 1; k < n; k++) x ^= (uint8_t)out[k];
  const char *hex = "0123456789ABCDEF";
  out[n++] = '*';
  out[n++] = hex[x >> 4];
  out[n++] = hex[x & 0x0F];
  out[n++] = '\r';
  out[n++] = '\n';
  out[n] = '\0';
  return n;
}

#endif
