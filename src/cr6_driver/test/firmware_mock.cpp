// The sonar board's sketch on the host: an Arduino API over simulated HC-SR04s.
// Usage: firmware_mock <left> <front> <right>, each cm, N (no echo), E (unplugged) or
// S (echo stuck high); prints what one loop() of the sketch prints.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <stdint.h>

const int LOW = 0, HIGH = 1, INPUT = 0, OUTPUT = 1;
static unsigned long now_us = 0;
static unsigned long trigger_at[3] = {0, 0, 0};
static bool triggered[3] = {false, false, false}, trig_high[3] = {false, false, false};
static long echo_us[3];  // length of the echo pulse; -1: never rises; -2: stuck high

static int sensor_of(uint8_t pin, bool echo) {
  for (int k = 0; k < 3; k++)
    if (pin == (echo ? 3 + 2 * k : 2 + 2 * k)) return k;  // the sketch's pins
  std::abort();
}
unsigned long micros() { return now_us++; }
void delayMicroseconds(unsigned int us) { now_us += us; }
void delay(unsigned long ms) { now_us += 1000 * ms; }
void pinMode(uint8_t, int) {}
static int echo_level(int k);
void digitalWrite(uint8_t pin, int value) {
  int k = sensor_of(pin, false);
  for (int j = 0; j < 3; j++)  // a ping while another is still listening: crosstalk
    if (value == HIGH && j != k && echo_us[j] != -2 && echo_level(j) == HIGH) std::abort();
  if (trig_high[k] && value == LOW) { trigger_at[k] = now_us; triggered[k] = true; }
  trig_high[k] = value == HIGH;
}
static int echo_level(int k) {
  if (echo_us[k] == -2) return HIGH;
  if (!triggered[k] || echo_us[k] == -1) return LOW;
  unsigned long rise = trigger_at[k] + 450;
  return now_us >= rise && now_us < rise + (unsigned long)echo_us[k] ? HIGH : LOW;
}
int digitalRead(uint8_t pin) { return echo_level(sensor_of(pin, true)); }
struct {
  void begin(unsigned long) {}
  void print(const char *s) { std::fputs(s, stdout); }
} Serial;

#include "sonar_board.ino"

int main(int argc, char **argv) {
  if (argc != 4) return 2;
  for (int k = 0; k < 3; k++) {
    const char *a = argv[k + 1];
    echo_us[k] = !std::strcmp(a, "N") ? 38000 : !std::strcmp(a, "E") ? -1
               : !std::strcmp(a, "S") ? -2 : 58 * std::atol(a) + 29;
  }
  setup();
  loop();
  return 0;
}
