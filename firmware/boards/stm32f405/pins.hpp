#pragma once
// The valve controller board's pin map, in one place (STM32F405RG, LQFP64). Alternate functions from DS8626
// table 9; the README has the same table with the wiring. Every driver takes its pins from here.
//
//   signal                 pin   mode / AF    to
//   CAN1_RX                PB8   AF9          CAN transceiver RXD (e.g. TJA1051T/3)
//   CAN1_TX                PB9   AF9          CAN transceiver TXD
//   CAN_STB (standby)      PB7   out, low     transceiver S/STB: low = normal mode
//   DAC_OUT1 (valve 0)     PA4   analog       front end -> Enfield driver 0 command input
//   DAC_OUT2 (valve 1)     PA5   analog       front end -> Enfield driver 1 command input
//   VALVE_EN               PB12  out, low     both drivers' enable: high only while the DACs are configured
//   PRESSURE0 (ADC123_IN10) PC0  analog       bladder 0 sensor through the 2/3 divider
//   PRESSURE1 (ADC123_IN11) PC1  analog       bladder 1 sensor through the 2/3 divider
//   SPI1_SCK               PB3   AF5          IMU SCLK (PA5, the usual SCK, is DAC_OUT2)
//   SPI1_MISO              PB4   AF5          IMU SDO
//   SPI1_MOSI              PB5   AF5          IMU SDI
//   IMU_CS                 PC4   out, high    IMU CS (active low)
//   IMU_INT1 (data ready)  PC5   in           IMU INT1, push-pull active high
//   STATUS_LED             PC13  out          LED to 3V3 through 1k (low = on); PC13 sinks 3 mA at most
//   SWDIO / SWCLK          PA13 / PA14        debug connector (ST-LINK): never reconfigured
// PB3 and PB4 are JTDO/NJTRST after reset; the board is debugged over SWD only, so they are free for SPI1.

#include <cstdint>

namespace softjoint::board::pins {

enum class Port : uint8_t { kA = 0, kB = 1, kC = 2 };

struct Pin {
  Port port;
  uint8_t number;  // 0..15
  uint8_t af;      // alternate function number, 0 when not an AF pin
};

inline constexpr Pin kCanRx{Port::kB, 8, 9};
inline constexpr Pin kCanTx{Port::kB, 9, 9};
inline constexpr Pin kCanStandby{Port::kB, 7, 0};
inline constexpr Pin kDacValve0{Port::kA, 4, 0};
inline constexpr Pin kDacValve1{Port::kA, 5, 0};
inline constexpr Pin kValveEnable{Port::kB, 12, 0};
inline constexpr Pin kPressure0{Port::kC, 0, 0};
inline constexpr Pin kPressure1{Port::kC, 1, 0};
inline constexpr Pin kSpiSck{Port::kB, 3, 5};
inline constexpr Pin kSpiMiso{Port::kB, 4, 5};
inline constexpr Pin kSpiMosi{Port::kB, 5, 5};
inline constexpr Pin kImuCs{Port::kC, 4, 0};
inline constexpr Pin kImuDataReady{Port::kC, 5, 0};
inline constexpr Pin kStatusLed{Port::kC, 13, 0};

// ADC channels of the pressure inputs (PC0 = IN10, PC1 = IN11 on ADC1/2/3).
inline constexpr uint8_t kPressure0AdcChannel = 10;
inline constexpr uint8_t kPressure1AdcChannel = 11;

}  // namespace softjoint::board::pins
