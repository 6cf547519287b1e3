from celviewer.console import main

raise SystemExit(main())
