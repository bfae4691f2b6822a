//! Opening a real serial port for [`GrblTorch`](crate::GrblTorch) (feature `serial`).

use std::time::Duration;

/// Opens `path` (e.g. `/dev/ttyUSB0`) at `baud` (Grbl 1.1: 115200, interface.md) with 8N1 and
/// a read timeout of `timeout` per read; the returned port is `Read + Write`.
pub fn open(
    path: &str,
    baud: u32,
    timeout: Duration,
) -> Result<Box<dyn serialport::SerialPort>, serialport::Error> {
    serialport::new(path, baud).timeout(timeout).open()
}
