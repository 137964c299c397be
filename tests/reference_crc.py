"""An independent CRC for the E2E tests (tests/test_e2e.py, tests/test_bench.py): not a test module."""


def reference_crc8_sae_j1850(data: bytes) -> int:
    """Bit-by-bit CRC-8/SAE-J1850 written from its definition (poly x^8+x^4+x^3+x^2+1 = 0x1D,
    init 0xFF, MSB first, xorout 0xFF), independent of crccheck."""
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF
