// CR-6 sonar board: three HC-SR04 on an Arduino (Uno, Nano or Pro Mini, 5 V), printing
// one $SONAR line per scan for cr6_driver (see src/cr6_driver/README.md, "Sonar board").
//
// The pins. Each sensor has its own trigger and echo pin.
const uint8_t TRIG_PIN[3] = {2, 4, 6};  // left, front, right
const uint8_t ECHO_PIN[3] = {3, 5, 7};  // left, front, right
const unsigned long BAUD = 115200;      // the driver's `baud` (params/cr6.yaml)

#include "sonar_line.h"

// An echo pin that never rises after a trigger is a sensor that is not there (unplugged,
// no power): E. One that rises and stays high to the module's own timeout heard nothing: N.
const unsigned long RISE_TIMEOUT_US = 2000;   // the module raises echo about 0.5 ms after
const unsigned long ECHO_TIMEOUT_US = 25000;  // 25 ms: 4.3 m there and back, past 4 m
const unsigned long MODULE_TIMEOUT_US = 40000; // the module itself gives up after ~38 ms
const unsigned long SETTLE_MS = 10;           // late echoes die away before the next ping

int16_t ping(uint8_t k) {
  if (digitalRead(ECHO_PIN[k]) == HIGH) return SONAR_FAULT;  // stuck high: a wiring fault
  digitalWrite(TRIG_PIN[k], LOW);
  delayMicroseconds(2);
  digitalWrite(TRIG_PIN[k], HIGH);
  delayMicroseconds(10);
  digitalWrite(TRIG_PIN[k], LOW);
  unsigned long start = micros();
  while (digitalRead(ECHO_PIN[k]) == LOW) {
    if (micros() - start > RISE_TIMEOUT_US) return SONAR_FAULT;
  }
  unsigned long rise = micros();
  while (digitalRead(ECHO_PIN[k]) == HIGH) {
    if (micros() - rise > ECHO_TIMEOUT_US) {
      // Still listening: the next sensor's ping would be this one's echo. Wait it out.
      while (digitalRead(ECHO_PIN[k]) == HIGH && micros() - rise < MODULE_TIMEOUT_US) {}
      return SONAR_NO_ECHO;
    }
  }
  unsigned long cm = (micros() - rise) / 58;  // sound: 58 us per cm there and back
  return cm > SONAR_MAX_CM ? SONAR_NO_ECHO : (int16_t)cm;
}

void setup() {
  Serial.begin(BAUD);
  for (uint8_t k = 0; k < 3; k++) {
    pinMode(TRIG_PIN[k], OUTPUT);
    digitalWrite(TRIG_PIN[k], LOW);
    pinMode(ECHO_PIN[k], INPUT);
  }
}

void loop() {
  int16_t reading[3];
  // In turn, never together: a sensor must not hear another's ping.
  for (uint8_t k = 0; k < 3; k++) {
    reading[k] = ping(k);
    delay(SETTLE_MS);
  }
  char line[SONAR_LINE_MAX];
  sonar_line(line, reading[0], reading[1], reading[2]);
  Serial.print(line);
}
