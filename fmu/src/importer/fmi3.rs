//! FMI 3 importer (to come).
