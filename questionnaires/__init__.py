"""SUS, raw NASA-TLX and the Van der Laan acceptance scale: items as data, validation, scoring."""
