"""Online black-box identification with a SERNN trained by MRLS (Son 1998, ch. 4-6)."""
