from celviewer.bench.run import main

raise SystemExit(main())
